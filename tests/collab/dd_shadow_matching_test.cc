// DdMatchOptions::Validate (dd_shadow_matching.h): every member named with its value, and the
// message passed on by CollabOptions::Validate, where the options enter from the commands.
// DD shadow matching itself is tested on the five receivers in collaborative_test.cc.
#include "canyon/collab/dd_shadow_matching.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "canyon/collab/collaborative.h"

namespace canyon::collab {
namespace {

TEST(DdMatchOptions, ValidateNamesTheMemberAndItsValue) {
  EXPECT_EQ(DdMatchOptions{}.Validate(), "");
  const auto message = [](auto change) {
    DdMatchOptions o;
    change(o);
    return o.Validate();
  };
  EXPECT_EQ(message([](DdMatchOptions& o) { o.sigma_m = 0.0; }),
            "DdMatchOptions::sigma_m = 0.000, must be > 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.sigma_m = NAN; }),
            "DdMatchOptions::sigma_m = nan, must be > 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.truncation = -2.5; }),
            "DdMatchOptions::truncation = -2.500, must be > 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.nlos_cost = -1.0; }),
            "DdMatchOptions::nlos_cost = -1.000, must be >= 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.tie = INFINITY; }),
            "DdMatchOptions::tie = inf, must be >= 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.min_satellites = 1; }),
            "DdMatchOptions::min_satellites = 1, must be >= 2");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.cn0_weight = -0.5; }),
            "DdMatchOptions::cn0_weight = -0.500, must be >= 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.helper_consistency_m = 0.0; }),
            "DdMatchOptions::helper_consistency_m = 0.000, must be > 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.max_inconsistent_per_pair = -1; }),
            "DdMatchOptions::max_inconsistent_per_pair = -1, must be >= 0");
  // The ephemeris selection's own message.
  DdMatchOptions o;
  o.ephemeris.max_age_s[0] = -1.0;
  gnss::EphemerisSelectionOptions e;
  e.max_age_s[0] = -1.0;
  EXPECT_FALSE(e.Validate().empty());
  EXPECT_EQ(o.Validate(), e.Validate());
}

TEST(DdMatchOptions, CollabOptionsPassTheMessageOn) {
  CollabOptions o;
  o.dd_match.min_satellites = 0;
  EXPECT_EQ(o.Validate(), "DdMatchOptions::min_satellites = 0, must be >= 2");
}

}  // namespace
}  // namespace canyon::collab
