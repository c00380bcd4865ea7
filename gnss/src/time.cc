#include "canyon/gnss/time.h"

#include <array>
#include <cassert>
#include <cmath>
#include <cstdio>

namespace canyon::gnss {
namespace {

constexpr std::int64_t kSecondsPerDay = 86400;
constexpr std::int64_t kNsPerDay = kSecondsPerDay * kNsPerSecond;
// Days from 1970-01-01 to the GPS epoch 1980-01-06.
constexpr std::int64_t kGpsEpochUnixDays = 3657;

// Days since 1970-01-01 of a proleptic Gregorian date, by counting 400-year eras of 146097 days
// with March as the first month (so that the leap day ends the year).
constexpr std::int64_t DaysFromCivil(std::int64_t y, int m, int d) {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const std::int64_t year_of_era = y - era * 400;
  const std::int64_t month_from_march = m > 2 ? m - 3 : m + 9;
  const std::int64_t day_of_year = (153 * month_from_march + 2) / 5 + d - 1;
  const std::int64_t day_of_era =
      year_of_era * 365 + year_of_era / 4 - year_of_era / 100 + day_of_year;
  return era * 146097 + day_of_era - 719468;
}

struct Ymd {
  std::int64_t year;
  int month;
  int day;
};
// Inverse of DaysFromCivil.
constexpr Ymd CivilFromDays(std::int64_t z) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const std::int64_t day_of_era = z - era * 146097;
  const std::int64_t year_of_era =
      (day_of_era - day_of_era / 1460 + day_of_era / 36524 - day_of_era / 146096) / 365;
  const std::int64_t day_of_year =
      day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
  const std::int64_t mp = (5 * day_of_year + 2) / 153;
  const int d = static_cast<int>(day_of_year - (153 * mp + 2) / 5 + 1);
  const int m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  return Ymd{year_of_era + era * 400 + (m <= 2 ? 1 : 0), m, d};
}

bool IsLeapYear(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }
int DaysInMonth(int y, int m) {
  static constexpr std::array<int, 12> kDays = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && IsLeapYear(y) ? 29 : kDays[m - 1];
}

// Floor division for negative numerators.
constexpr std::int64_t FloorDiv(std::int64_t a, std::int64_t b) {
  return a / b - ((a % b != 0) && ((a < 0) != (b < 0)) ? 1 : 0);
}

// Leap seconds: UTC dates from which GPST - UTC takes the given value (IERS Bulletin C).
struct LeapEntry {
  int year, month, day;
  int gps_minus_utc_s;
};
constexpr std::array<LeapEntry, 18> kLeapTable = {{
    {1981, 7, 1, 1},
    {1982, 7, 1, 2},
    {1983, 7, 1, 3},
    {1985, 7, 1, 4},
    {1988, 1, 1, 5},
    {1990, 1, 1, 6},
    {1991, 1, 1, 7},
    {1992, 7, 1, 8},
    {1993, 7, 1, 9},
    {1994, 7, 1, 10},
    {1996, 1, 1, 11},
    {1997, 7, 1, 12},
    {1999, 1, 1, 13},
    {2006, 1, 1, 14},
    {2009, 1, 1, 15},
    {2012, 7, 1, 16},
    {2015, 7, 1, 17},
    {2017, 1, 1, 18},
}};

// Nanoseconds since the GPS epoch of a calendar label, as if the label were in GPST.
std::int64_t LabelNs(const CivilTime& c) {
  const std::int64_t days = DaysFromCivil(c.year, c.month, c.day) - kGpsEpochUnixDays;
  return days * kNsPerDay +
         (static_cast<std::int64_t>(c.hour) * 3600 + c.minute * 60) * kNsPerSecond + c.second_ns;
}

CivilTime CivilFromLabelNs(std::int64_t ns) {
  const std::int64_t days = FloorDiv(ns, kNsPerDay);
  std::int64_t ns_of_day = ns - days * kNsPerDay;
  const Ymd ymd = CivilFromDays(days + kGpsEpochUnixDays);
  CivilTime c;
  c.year = static_cast<int>(ymd.year);
  c.month = ymd.month;
  c.day = ymd.day;
  c.hour = static_cast<int>(ns_of_day / (3600 * kNsPerSecond));
  ns_of_day -= static_cast<std::int64_t>(c.hour) * 3600 * kNsPerSecond;
  c.minute = static_cast<int>(ns_of_day / (60 * kNsPerSecond));
  c.second_ns = ns_of_day - static_cast<std::int64_t>(c.minute) * 60 * kNsPerSecond;
  return c;
}

// GPST - UTC for a UTC label expressed as label nanoseconds.
int GpsMinusUtcAtUtcLabel(std::int64_t utc_label_ns) {
  int leap = 0;
  for (const LeapEntry& e : kLeapTable) {
    const std::int64_t start =
        (DaysFromCivil(e.year, e.month, e.day) - kGpsEpochUnixDays) * kNsPerDay;
    if (utc_label_ns >= start) leap = e.gps_minus_utc_s;
  }
  return leap;
}

}  // namespace

GpsTime GpsTime::FromWeekTow(int week, double tow_s) {
  return FromNs(static_cast<std::int64_t>(week) * kNsPerWeek +
                static_cast<std::int64_t>(std::llround(tow_s * 1e9)));
}

int GpsTime::Week() const { return static_cast<int>(FloorDiv(ns_, kNsPerWeek)); }
std::int64_t GpsTime::TowNs() const { return ns_ - static_cast<std::int64_t>(Week()) * kNsPerWeek; }
double GpsTime::Tow_s() const { return static_cast<double>(TowNs()) * 1e-9; }

GpsTime GpsTime::operator+(double seconds) const {
  return FromNs(ns_ + static_cast<std::int64_t>(std::llround(seconds * 1e9)));
}

std::string_view ToString(TimeSystem system) {
  switch (system) {
    case TimeSystem::kGpst:
      return "GPS";
    case TimeSystem::kGst:
      return "GAL";
    case TimeSystem::kBdt:
      return "BDT";
    case TimeSystem::kQzsst:
      return "QZS";
    case TimeSystem::kIrnsst:
      return "IRN";
    case TimeSystem::kUtc:
      return "UTC";
    case TimeSystem::kGlonasst:
      return "GLO";
  }
  return "GPS";
}

std::optional<TimeSystem> TimeSystemFromRinex(std::string_view name) {
  if (name == "GPS") return TimeSystem::kGpst;
  if (name == "GAL") return TimeSystem::kGst;
  if (name == "BDT" || name == "BDS") return TimeSystem::kBdt;
  if (name == "QZS") return TimeSystem::kQzsst;
  if (name == "IRN") return TimeSystem::kIrnsst;
  if (name == "UTC") return TimeSystem::kUtc;
  if (name == "GLO") return TimeSystem::kGlonasst;
  return std::nullopt;
}

bool IsValid(const CivilTime& c) {
  if (!(c.month >= 1 && c.month <= 12)) return false;
  if (!(c.day >= 1 && c.day <= DaysInMonth(c.year, c.month))) return false;
  if (!(c.hour >= 0 && c.hour <= 23 && c.minute >= 0 && c.minute <= 59)) return false;
  return c.second_ns >= 0 && c.second_ns < 61 * kNsPerSecond;
}

std::optional<GpsTime> ParseCivilTime(std::string_view text, TimeSystem system) {
  const std::string copy(text);
  CivilTime c;
  double second = 0.0;
  char tail = 0;
  if (std::sscanf(copy.c_str(), "%d-%d-%d %d:%d:%lf%c", &c.year, &c.month, &c.day, &c.hour,
                  &c.minute, &second, &tail) != 6) {
    return std::nullopt;
  }
  if (!(second >= 0.0 && second < 61.0)) return std::nullopt;
  c.second_ns = static_cast<std::int64_t>(std::llround(second * 1e9));
  if (!IsValid(c)) return std::nullopt;
  return GpsTimeFromCivil(c, system);
}

int DayOfYear(const CivilTime& c) {
  return static_cast<int>(DaysFromCivil(c.year, c.month, c.day) - DaysFromCivil(c.year, 1, 1)) + 1;
}

std::string FormatCivil(const CivilTime& c, int decimals) {
  assert(decimals >= 0 && decimals <= 9);
  std::int64_t scale = 1;
  for (int i = 0; i < 9 - decimals; ++i) scale *= 10;
  // Round to the requested decimals, carrying into the minute when needed.
  CivilTime r = c;
  std::int64_t rounded = (c.second_ns + scale / 2) / scale * scale;
  if (rounded >= 60 * kNsPerSecond) {
    r = CivilFromLabelNs(LabelNs(c) - c.second_ns + rounded);
    rounded = r.second_ns;
  }
  const std::int64_t whole = rounded / kNsPerSecond;
  const std::int64_t frac = (rounded % kNsPerSecond) / scale;
  char buf[64];
  if (decimals == 0) {
    std::snprintf(buf,
                  sizeof buf,
                  "%04d/%02d/%02d %02d:%02d:%02lld",
                  r.year,
                  r.month,
                  r.day,
                  r.hour,
                  r.minute,
                  static_cast<long long>(whole));
  } else {
    std::snprintf(buf,
                  sizeof buf,
                  "%04d/%02d/%02d %02d:%02d:%02lld.%0*lld",
                  r.year,
                  r.month,
                  r.day,
                  r.hour,
                  r.minute,
                  static_cast<long long>(whole),
                  decimals,
                  static_cast<long long>(frac));
  }
  return buf;
}

GpsTime GpsTimeFromCivil(const CivilTime& label, TimeSystem system) {
  assert(IsValid(label));
  const std::int64_t ns = LabelNs(label);
  switch (system) {
    case TimeSystem::kGpst:
    case TimeSystem::kGst:
    case TimeSystem::kQzsst:
    case TimeSystem::kIrnsst:
      return GpsTime::FromNs(ns);
    case TimeSystem::kBdt:
      return GpsTime::FromNs(ns - kBdtMinusGpst_s * kNsPerSecond);
    case TimeSystem::kUtc:
      return GpsTime::FromNs(ns + GpsMinusUtcAtUtcLabel(ns) * kNsPerSecond);
    case TimeSystem::kGlonasst: {
      const std::int64_t utc = ns - 3 * 3600 * kNsPerSecond;
      return GpsTime::FromNs(utc + GpsMinusUtcAtUtcLabel(utc) * kNsPerSecond);
    }
  }
  return GpsTime::FromNs(ns);
}

int GpsMinusUtcSeconds(const GpsTime& t) {
  // A UTC label is GPST - leap; the leap count at that label decides (checked both ways so the
  // instants just after a leap second resolve correctly).
  int leap = GpsMinusUtcAtUtcLabel(t.ns());
  for (int i = 0; i < 2; ++i) leap = GpsMinusUtcAtUtcLabel(t.ns() - leap * kNsPerSecond);
  return leap;
}

GpsTime GpsTimeFromUnixNs(std::int64_t unix_ns) {
  // The POSIX count is a UTC label: 86400 s a day, leap seconds left out.
  const std::int64_t utc_label_ns = unix_ns - kGpsEpochUnixDays * kNsPerDay;
  return GpsTime::FromNs(utc_label_ns + GpsMinusUtcAtUtcLabel(utc_label_ns) * kNsPerSecond);
}

GpsTime GpsTimeFromUnixSeconds(double unix_s) {
  // Whole and fractional seconds apart: a double holds today's UNIX seconds to ~0.2 us only.
  const double whole_s = std::floor(unix_s);
  return GpsTimeFromUnixNs(static_cast<std::int64_t>(whole_s) * kNsPerSecond +
                           static_cast<std::int64_t>(std::llround((unix_s - whole_s) * 1e9)));
}

std::int64_t UnixNsFromGpsTime(const GpsTime& t) {
  return t.ns() - GpsMinusUtcSeconds(t) * kNsPerSecond + kGpsEpochUnixDays * kNsPerDay;
}

CivilTime CivilFromGpsTime(const GpsTime& t, TimeSystem system) {
  switch (system) {
    case TimeSystem::kGpst:
    case TimeSystem::kGst:
    case TimeSystem::kQzsst:
    case TimeSystem::kIrnsst:
      return CivilFromLabelNs(t.ns());
    case TimeSystem::kBdt:
      return CivilFromLabelNs(t.ns() + kBdtMinusGpst_s * kNsPerSecond);
    case TimeSystem::kUtc:
      return CivilFromLabelNs(t.ns() - GpsMinusUtcSeconds(t) * kNsPerSecond);
    case TimeSystem::kGlonasst:
      return CivilFromLabelNs(t.ns() - GpsMinusUtcSeconds(t) * kNsPerSecond +
                              3 * 3600 * kNsPerSecond);
  }
  return CivilFromLabelNs(t.ns());
}

int BdsWeek(const GpsTime& t) {
  return static_cast<int>(FloorDiv(t.ns() + kBdtMinusGpst_s * kNsPerSecond, kNsPerWeek) -
                          kBdsWeekZeroInGpsWeeks);
}

double BdsSow_s(const GpsTime& t) {
  const std::int64_t bdt = t.ns() + kBdtMinusGpst_s * kNsPerSecond;
  return static_cast<double>(bdt - FloorDiv(bdt, kNsPerWeek) * kNsPerWeek) * 1e-9;
}

GpsTime GpsTimeFromBdsWeekSow(int bds_week, double sow_s) {
  const std::int64_t bdt_ns =
      (static_cast<std::int64_t>(bds_week) + kBdsWeekZeroInGpsWeeks) * kNsPerWeek +
      static_cast<std::int64_t>(std::llround(sow_s * 1e9));
  return GpsTime::FromNs(bdt_ns - kBdtMinusGpst_s * kNsPerSecond);
}

GpsTime NearestWithTow(const GpsTime& near, double tow_s) {
  GpsTime candidate = GpsTime::FromWeekTow(near.Week(), tow_s);
  const double half_week = 0.5 * static_cast<double>(kSecondsPerWeek);
  if (candidate - near > half_week) return candidate.PlusNs(-kNsPerWeek);
  if (near - candidate > half_week) return candidate.PlusNs(kNsPerWeek);
  return candidate;
}

}  // namespace canyon::gnss
