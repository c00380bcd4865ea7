#include "canyon/gnss/time.h"

#include <random>

#include <gtest/gtest.h>

namespace canyon::gnss {
namespace {

CivilTime Civil(int y, int mo, int d, int h, int mi, double s) {
  return CivilTime{y, mo, d, h, mi, static_cast<std::int64_t>(std::llround(s * 1e9))};
}

TEST(GpsTime, ParseCivilTimeOfCommandsAndScenarios) {
  const auto t = ParseCivilTime("2020-06-03 03:02:27");
  ASSERT_TRUE(t);
  EXPECT_EQ(t->Week(), 2108);
  EXPECT_DOUBLE_EQ(t->Tow_s(), 3 * 86400.0 + 3 * 3600 + 2 * 60 + 27);
  const auto f = ParseCivilTime("2020-06-03 03:02:27.004");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->ns() - t->ns(), 4000000);
  // UTC labels are 18 s behind GPST in 2020.
  EXPECT_EQ(*ParseCivilTime("2020-06-03 03:02:09", TimeSystem::kUtc) - *t, 0.0);
  for (const char* bad : {"2020-06-03", "2020-06-03 03:02:27 x", "2020-02-30 00:00:00",
                          "2020-06-03 24:00:00", "2020-06-03 03:02:-1", "03:02:27 2020-06-03"}) {
    EXPECT_FALSE(ParseCivilTime(bad)) << bad;
  }
}

TEST(GpsTime, EpochIsWeekZero) {
  const GpsTime t = GpsTimeFromCivil(Civil(1980, 1, 6, 0, 0, 0));
  EXPECT_EQ(t.ns(), 0);
  EXPECT_EQ(t.Week(), 0);
  EXPECT_EQ(t.TowNs(), 0);
}

TEST(GpsTime, WeekAndTowOfAKnownEpoch) {
  // The first epoch of the HK F9P file: RTKLIB reports week 2108, 270147.004 s.
  const GpsTime t = GpsTimeFromCivil(Civil(2020, 6, 3, 3, 2, 27.004));
  EXPECT_EQ(t.Week(), 2108);
  EXPECT_EQ(t.TowNs(), 270147'004'000'000LL);
  EXPECT_EQ(t, GpsTime::FromWeekTow(2108, 270147.004));
}

TEST(GpsTime, ArithmeticIsExactToTheNanosecond) {
  const GpsTime t = GpsTime::FromWeekTowNs(2155, 327600LL * kNsPerSecond);
  EXPECT_EQ((t + 0.075).ns() - t.ns(), 75'000'000);
  EXPECT_DOUBLE_EQ((t + 1.5) - t, 1.5);
  EXPECT_EQ((t - 604800.0).Week(), 2154);
  EXPECT_LT(t, t.PlusNs(1));
}

TEST(GpsTime, NegativeTimesFloorToEarlierWeeks) {
  const GpsTime t = GpsTime::FromNs(-1);
  EXPECT_EQ(t.Week(), -1);
  EXPECT_EQ(t.TowNs(), kNsPerWeek - 1);
}

TEST(TimeScales, LeapSecondsAroundTheLastStep) {
  // 18 s from 2017-01-01 00:00:00 UTC, 17 s before (IERS Bulletin C 52).
  const GpsTime before = GpsTimeFromCivil(Civil(2016, 12, 31, 23, 59, 59), TimeSystem::kUtc);
  const GpsTime after = GpsTimeFromCivil(Civil(2017, 1, 1, 0, 0, 0), TimeSystem::kUtc);
  EXPECT_EQ(GpsMinusUtcSeconds(before), 17);
  EXPECT_EQ(GpsMinusUtcSeconds(after), 18);
  EXPECT_EQ(after - before, 2.0);  // the inserted leap second 23:59:60
  EXPECT_EQ(GpsMinusUtcSeconds(GpsTimeFromCivil(Civil(1980, 6, 1, 0, 0, 0))), 0);
  EXPECT_EQ(GpsMinusUtcSeconds(GpsTimeFromCivil(Civil(2005, 4, 2, 0, 0, 0))), 13);
  EXPECT_EQ(GpsMinusUtcSeconds(GpsTimeFromCivil(Civil(2021, 4, 28, 19, 0, 0))), 18);
}

// UNIX time (the POSIX count of UTC seconds, leap seconds left out) against closed forms: the
// GPS epoch 1980-01-06 is 3657 days after 1970-01-01, i.e. UNIX 315964800 s, and GPST - UTC is
// 0 there, 1 s from 1981-07-01 and 18 s from 2017-01-01 (IERS Bulletin C).
TEST(TimeScales, UnixTimeClosedForms) {
  constexpr std::int64_t kS = kNsPerSecond;
  EXPECT_EQ(GpsTimeFromUnixNs(315964800 * kS).ns(), 0);
  EXPECT_EQ(GpsTimeFromUnixSeconds(315964800.0).ns(), 0);
  // 1981-07-01 00:00:00 UTC: 4199 days after 1970-01-01; one leap second from then on.
  EXPECT_EQ(GpsTimeFromUnixNs(4199 * 86400 * kS - 1).ns(), (4199 - 3657) * 86400 * kS - 1);
  EXPECT_EQ(GpsTimeFromUnixNs(4199 * 86400 * kS).ns(), (4199 - 3657) * 86400 * kS + kS);
  // 2017-01-01 00:00:00 UTC = UNIX 1483228800 s: 18 s; the second before it, 17 s, so two GPST
  // seconds lie between the UNIX seconds 1483228799 and 1483228800 (23:59:60 was inserted).
  const GpsTime before = GpsTimeFromUnixNs(1483228799 * kS);
  const GpsTime after = GpsTimeFromUnixNs(1483228800 * kS);
  EXPECT_EQ(before.ns(), (1483228799 - 315964800 + 17) * kS);
  EXPECT_EQ(after.ns(), (1483228800 - 315964800 + 18) * kS);
  EXPECT_EQ(after - before, 2.0);
  // GPS week 2000 began 2018-05-06 00:00:00 GPST, 23:59:42 UTC of the day before.
  const GpsTime week2000 = GpsTimeFromUnixSeconds(315964800.0 + 2000 * 604800.0 - 18.0);
  EXPECT_EQ(week2000.Week(), 2000);
  EXPECT_EQ(week2000.TowNs(), 0);
  EXPECT_EQ(CivilFromGpsTime(week2000, TimeSystem::kUtc), Civil(2018, 5, 5, 23, 59, 42));
  // Fractions of a second survive a double of today's magnitude (0.2 us apart).
  EXPECT_EQ(GpsTimeFromUnixSeconds(1700000000.25).ns() - GpsTimeFromUnixNs(1700000000 * kS).ns(),
            250'000'000);
}

// The same instants as the UTC calendar labels name them, and back to the UNIX count.
TEST(TimeScales, UnixTimeAgreesWithUtcLabelsAndRoundTrips) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::int64_t> ns(315964800LL * kNsPerSecond,
                                                 4102444800LL * kNsPerSecond);  // 1980 .. 2100
  for (int i = 0; i < 2000; ++i) {
    const std::int64_t unix_ns = ns(rng);
    const GpsTime t = GpsTimeFromUnixNs(unix_ns);
    const std::int64_t days = unix_ns / (86400 * kNsPerSecond);
    const std::int64_t of_day = unix_ns - days * 86400 * kNsPerSecond;
    CivilTime label = CivilFromGpsTime(GpsTime::FromNs((days - 3657) * 86400 * kNsPerSecond));
    label.hour = static_cast<int>(of_day / (3600 * kNsPerSecond));
    label.minute = static_cast<int>(of_day / (60 * kNsPerSecond) % 60);
    label.second_ns = of_day % (60 * kNsPerSecond);
    ASSERT_EQ(t, GpsTimeFromCivil(label, TimeSystem::kUtc)) << unix_ns;
    ASSERT_EQ(UnixNsFromGpsTime(t), unix_ns);
  }
  // The inserted second 2016-12-31 23:59:60 UTC has no UNIX count of its own: it maps onto
  // 23:59:59 again.
  const GpsTime leap = GpsTimeFromUnixNs(1483228799LL * kNsPerSecond) + 1.5;
  EXPECT_EQ(UnixNsFromGpsTime(leap), 1483228799LL * kNsPerSecond + 500'000'000);
}

TEST(TimeScales, BeidouTimeIsGpsMinus14Seconds) {
  // BDT week 0 starts 2006-01-01 00:00:00 UTC (BDS-SIS-ICD-B1I 4.2), when GPST - UTC = 14 s.
  const GpsTime bdt0 = GpsTimeFromBdsWeekSow(0, 0.0);
  EXPECT_EQ(bdt0, GpsTimeFromCivil(Civil(2006, 1, 1, 0, 0, 0), TimeSystem::kUtc));
  EXPECT_EQ(bdt0, GpsTimeFromCivil(Civil(2006, 1, 1, 0, 0, 0), TimeSystem::kBdt));
  EXPECT_EQ(bdt0.Week(), 1356);
  EXPECT_EQ(bdt0.TowNs(), 14 * kNsPerSecond);
  const GpsTime t = GpsTimeFromCivil(Civil(2020, 6, 3, 1, 0, 0), TimeSystem::kBdt);
  EXPECT_EQ(CivilFromGpsTime(t), Civil(2020, 6, 3, 1, 0, 14));
  EXPECT_EQ(BdsWeek(t), 752);
  EXPECT_DOUBLE_EQ(BdsSow_s(t), 3 * 86400.0 + 3600.0);
}

TEST(TimeScales, GlonassTimeIsUtcPlusThreeHours) {
  const GpsTime t = GpsTimeFromCivil(Civil(2020, 6, 3, 1, 45, 0), TimeSystem::kUtc);
  EXPECT_EQ(CivilFromGpsTime(t, TimeSystem::kGlonasst), Civil(2020, 6, 3, 4, 45, 0));
  EXPECT_EQ(CivilFromGpsTime(t, TimeSystem::kGpst), Civil(2020, 6, 3, 1, 45, 18));
}

TEST(TimeScales, EveryScaleRoundTrips) {
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<std::int64_t> ns(0, 45LL * 365 * 86400 * kNsPerSecond);
  for (TimeSystem s : {TimeSystem::kGpst,
                       TimeSystem::kGst,
                       TimeSystem::kBdt,
                       TimeSystem::kQzsst,
                       TimeSystem::kIrnsst,
                       TimeSystem::kUtc,
                       TimeSystem::kGlonasst}) {
    for (int i = 0; i < 2000; ++i) {
      const GpsTime t = GpsTime::FromNs(ns(rng));
      const CivilTime c = CivilFromGpsTime(t, s);
      ASSERT_TRUE(IsValid(c));
      ASSERT_EQ(GpsTimeFromCivil(c, s), t) << ToString(s) << " " << FormatCivil(c, 9);
    }
  }
}

TEST(CivilTime, ValidityAndDayOfYear) {
  EXPECT_TRUE(IsValid(Civil(2020, 2, 29, 0, 0, 0)));
  EXPECT_FALSE(IsValid(Civil(2021, 2, 29, 0, 0, 0)));
  EXPECT_FALSE(IsValid(Civil(2021, 13, 1, 0, 0, 0)));
  EXPECT_FALSE(IsValid(Civil(2021, 1, 1, 24, 0, 0)));
  EXPECT_FALSE(IsValid(Civil(2021, 1, 1, 0, 0, 61)));
  EXPECT_EQ(DayOfYear(Civil(2020, 6, 3, 0, 0, 0)), 155);   // the HKSC files are day 155
  EXPECT_EQ(DayOfYear(Civil(2021, 4, 28, 0, 0, 0)), 118);  // slac1180
  EXPECT_EQ(DayOfYear(Civil(2005, 4, 2, 0, 0, 0)), 92);    // 07590920
}

TEST(CivilTime, FormattingRoundsAndCarries) {
  EXPECT_EQ(FormatCivil(Civil(2020, 6, 3, 3, 2, 27.004), 3), "2020/06/03 03:02:27.004");
  EXPECT_EQ(FormatCivil(Civil(2020, 12, 31, 23, 59, 59.9996), 3), "2021/01/01 00:00:00.000");
  EXPECT_EQ(FormatCivil(Civil(2020, 6, 3, 3, 2, 27.5), 0), "2020/06/03 03:02:28");
}

TEST(GpsTime, NearestWithTowResolvesRollover) {
  const GpsTime near = GpsTime::FromWeekTow(2000, 604700.0);
  EXPECT_EQ(NearestWithTow(near, 100.0), GpsTime::FromWeekTow(2001, 100.0));
  const GpsTime near2 = GpsTime::FromWeekTow(2000, 100.0);
  EXPECT_EQ(NearestWithTow(near2, 604700.0), GpsTime::FromWeekTow(1999, 604700.0));
  EXPECT_EQ(NearestWithTow(near2, 7200.0), GpsTime::FromWeekTow(2000, 7200.0));
}

}  // namespace
}  // namespace canyon::gnss
