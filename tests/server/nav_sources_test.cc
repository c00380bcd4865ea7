// The navigation data of the live server: its files merged with every source's latest set, in
// source id order; a source's new set replaces its old one; old snapshots stay as they were.
#include "canyon/server/nav_sources.h"

#include <gtest/gtest.h>

#include "../dds/dds_test_support.h"

namespace canyon::server {
namespace {

TEST(NavSourcesTest, SourcesMergeInIdOrderAndReplaceTheirOwnSet) {
  const gnss::NavData a = dds::testing::SyntheticNav(32);  // PRN 1..32 at one toe
  const gnss::NavData b = dds::testing::SyntheticNav(64);  // the same, and an hour later
  NavSources nav;
  EXPECT_TRUE(nav.empty());
  nav.Update("RX2", a);
  EXPECT_EQ(nav.merged()->NumEphemerides(), 32u);
  const auto before = nav.merged();
  nav.Update("RX1", a);  // the same sets from another source: deduplicated
  EXPECT_EQ(nav.merged()->NumEphemerides(), 32u);
  EXPECT_EQ(before->NumEphemerides(), 32u);  // an old snapshot stays as it was
  nav.Update("RX3", b);
  EXPECT_EQ(nav.merged()->NumEphemerides(), 64u);
  nav.Update("RX3", a);  // RX3's newer set replaces its previous one
  EXPECT_EQ(nav.merged()->NumEphemerides(), 32u);
  EXPECT_EQ(nav.num_sources(), 3u);
  EXPECT_TRUE(nav.merged()->gps_klobuchar.valid);

  // Files first: their header parameters win.
  gnss::NavData files = a;
  files.leap_seconds = 17;
  NavSources with_files(files);
  with_files.Update("RX1", a);
  EXPECT_EQ(with_files.merged()->leap_seconds, 17);
}

}  // namespace
}  // namespace canyon::server
