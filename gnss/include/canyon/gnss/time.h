// Time in canyon: one integer representation (nanoseconds of GPS time since the GPS epoch,
// 1980-01-06 00:00:00 GPST) and every other scale reached only through the conversions here.
//
// Scales (RINEX 3.04 section 3.7 and each system's ICD):
//   GPST                            the reference scale of GpsTime
//   GST (Galileo) = GPST            Galileo OS SIS ICD 5.1.2; the GGTO offset (tens of ns) is
//   ignored QZSST = GPST, IRNSST = GPST     IS-QZSS-PNT 3.2; IRNSS SPS ICD BDT = GPST - 14 s
//   BDS-SIS-ICD-B1I 4.2 (BDT epoch 2006-01-01 00:00:00 UTC) UTC = GPST - leap seconds       IERS
//   Bulletin C (18 s since 2017-01-01) GLONASST = UTC(SU) + 3 h        GLONASS ICD 5.1
//   section 3.3.3
#pragma once

#include <compare>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace canyon::gnss {

inline constexpr std::int64_t kNsPerSecond = 1'000'000'000;
inline constexpr std::int64_t kSecondsPerWeek = 604800;
inline constexpr std::int64_t kNsPerWeek = kSecondsPerWeek * kNsPerSecond;
inline constexpr std::int64_t kBdtMinusGpst_s = -14;
inline constexpr std::int64_t kBdsWeekZeroInGpsWeeks = 1356;  // BDT week 0 = GPS week 1356

class GpsTime {
 public:
  constexpr GpsTime() = default;
  static constexpr GpsTime FromNs(std::int64_t ns_since_gps_epoch) {
    GpsTime t;
    t.ns_ = ns_since_gps_epoch;
    return t;
  }
  static constexpr GpsTime FromWeekTowNs(int week, std::int64_t tow_ns) {
    return FromNs(static_cast<std::int64_t>(week) * kNsPerWeek + tow_ns);
  }
  // Rounds tow_s to the nearest nanosecond.
  static GpsTime FromWeekTow(int week, double tow_s);

  constexpr std::int64_t ns() const { return ns_; }
  int Week() const;
  std::int64_t TowNs() const;
  double Tow_s() const;

  // Time shifted by a number of seconds, rounded to the nearest nanosecond.
  GpsTime operator+(double seconds) const;
  GpsTime operator-(double seconds) const { return *this + (-seconds); }
  constexpr GpsTime PlusNs(std::int64_t ns) const { return FromNs(ns_ + ns); }
  // Difference in seconds. Exact to the nanosecond for spans under ~100 days.
  double operator-(const GpsTime& other) const {
    return static_cast<double>(ns_ - other.ns_) * 1e-9;
  }

  friend constexpr auto operator<=>(const GpsTime&, const GpsTime&) = default;

 private:
  std::int64_t ns_ = 0;
};

enum class TimeSystem { kGpst, kGst, kBdt, kQzsst, kIrnsst, kUtc, kGlonasst };
std::string_view ToString(
    TimeSystem system);  // RINEX names: "GPS", "GAL", "BDT", "QZS", "IRN", "UTC", "GLO"
std::optional<TimeSystem> TimeSystemFromRinex(std::string_view name);

// A calendar label (proleptic Gregorian), in whichever scale the caller says.
struct CivilTime {
  int year = 1980;
  int month = 1;
  int day = 6;
  int hour = 0;
  int minute = 0;
  std::int64_t second_ns = 0;  // nanoseconds into the minute, [0, 61e9)

  double Second() const { return static_cast<double>(second_ns) * 1e-9; }
  friend constexpr bool operator==(const CivilTime&, const CivilTime&) = default;
};

// True when the fields are a real date and time of day (second < 61 s allows a leap second).
bool IsValid(const CivilTime& civil);
// Day of the year, 1..366.
int DayOfYear(const CivilTime& civil);
// "2020/06/03 03:02:27.004" with `decimals` digits of seconds.
std::string FormatCivil(const CivilTime& civil, int decimals);

// "yyyy-mm-dd hh:mm:ss" or "yyyy-mm-dd hh:mm:ss.fff" (seconds to the nanosecond), the form
// the commands and scenario files take, read in `system`; nullopt when the text has another
// form or is not a real date and time.
std::optional<GpsTime> ParseCivilTime(std::string_view text,
                                      TimeSystem system = TimeSystem::kGpst);

// GPST <-> a calendar label read in `system`. The label must be valid (assert).
GpsTime GpsTimeFromCivil(const CivilTime& label, TimeSystem system = TimeSystem::kGpst);
CivilTime CivilFromGpsTime(const GpsTime& t, TimeSystem system = TimeSystem::kGpst);

// GPST - UTC in whole seconds at the instant t (IERS Bulletin C table, 0 before 1981-07-01).
int GpsMinusUtcSeconds(const GpsTime& t);

// GPST of a UNIX time: nanoseconds (or seconds, rounded to the nanosecond) since 1970-01-01
// 00:00:00 UTC on the POSIX count, which leaves the leap seconds out: the UTC instant plus
// GPST - UTC at it (1980-01-06 00:00:00 UTC = UNIX 315964800 s = GPST 0; from 2017-01-01
// 00:00:00 UTC on, GPST = UTC + 18 s). The one conversion of the system clock, the server's
// and the agent's, and of Android's UnixTimeMillis.
GpsTime GpsTimeFromUnixNs(std::int64_t unix_ns);
GpsTime GpsTimeFromUnixSeconds(double unix_s);
// Its inverse: the UNIX nanoseconds of a GPST instant. The GPST second of an inserted leap
// second (UTC 23:59:60) maps onto UNIX's 23:59:59 once more, as POSIX clocks repeat it.
std::int64_t UnixNsFromGpsTime(const GpsTime& t);

// BeiDou week and seconds of week (BDT) of a GPST instant, and back.
int BdsWeek(const GpsTime& t);
double BdsSow_s(const GpsTime& t);
GpsTime GpsTimeFromBdsWeekSow(int bds_week, double sow_s);

// The GPST instant whose time of week is tow_s, nearest to `near` (resolves week rollovers of
// fields that carry only a time of week).
GpsTime NearestWithTow(const GpsTime& near, double tow_s);

}  // namespace canyon::gnss
