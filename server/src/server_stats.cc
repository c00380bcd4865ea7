// The live server's counters and latency window (server_stats.h).
#include "canyon/server/server_stats.h"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>

namespace canyon::server {
namespace {

constexpr std::array<std::string_view, kNumRejectKinds> kKindNames = {"invalid-id",
                                                                      "stale",
                                                                      "ahead",
                                                                      "invalid-time",
                                                                      "too-many-measurements",
                                                                      "non-finite",
                                                                      "invalid-measurement",
                                                                      "late",
                                                                      "duplicate",
                                                                      "invalid-nav"};

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

}  // namespace

std::string_view ToString(RejectKind kind) { return kKindNames[static_cast<std::size_t>(kind)]; }

std::optional<RejectKind> RejectKindFromString(std::string_view name) {
  for (std::size_t i = 0; i < kKindNames.size(); ++i) {
    if (kKindNames[i] == name) return static_cast<RejectKind>(i);
  }
  return std::nullopt;
}

RejectKind ClassifyRejection(std::string_view reason) {
  if (StartsWith(reason, "agent_id")) return RejectKind::kInvalidId;
  // "rx_time: -86400 s from the reference time, must be within 60 s" (validate.cc).
  constexpr std::string_view kOffset = "rx_time: ";
  if (StartsWith(reason, kOffset) && reason.find("from the reference time") != reason.npos) {
    const std::string_view number = reason.substr(kOffset.size());
    double offset_s = 0.0;
    const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), offset_s);
    if (ec == std::errc() && offset_s > 0.0) return RejectKind::kAhead;
    return RejectKind::kStale;
  }
  if (StartsWith(reason, "rx_time")) return RejectKind::kInvalidTime;  // week, tow_ns
  if (StartsWith(reason, "measurements: ")) return RejectKind::kTooManyMeasurements;
  if (reason.find("must be finite") != reason.npos) return RejectKind::kNonFinite;
  return RejectKind::kInvalidMeasurement;
}

LatencyWindow::LatencyWindow(std::size_t capacity) : capacity_(capacity) {
  assert(capacity_ > 0);
  values_.reserve(capacity_);
}

void LatencyWindow::Add(double latency_s) {
  ++total_;
  if (values_.size() < capacity_) {
    values_.push_back(latency_s);
    return;
  }
  values_[next_] = latency_s;
  next_ = (next_ + 1) % capacity_;
}

double LatencyWindow::Percentile(double p) const {
  if (values_.empty()) return 0.0;
  std::vector<double> v = values_;
  // Nearest rank: the smallest value with at least p % of the values at or below it.
  const double rank = std::ceil(std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(v.size()));
  const std::size_t k = rank < 1.0 ? 0 : static_cast<std::size_t>(rank) - 1;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double LatencyWindow::Max() const {
  return values_.empty() ? 0.0 : *std::max_element(values_.begin(), values_.end());
}

std::uint64_t ServerStats::TotalRejected() const {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < kNumRejectKinds; ++i) {
    if (static_cast<RejectKind>(i) != RejectKind::kInvalidNav) n += rejected[i];
  }
  return n;
}

void ServerStats::Reject(RejectKind kind, const std::string& reason) {
  ++rejected[static_cast<std::size_t>(kind)];
  last_rejection = std::string(ToString(kind)) + ": " + reason;
}

std::string ServerStats::CountsLine() const {
  std::string s =
      "received " + std::to_string(raw_received) + ", accepted " + std::to_string(raw_accepted);
  for (std::size_t i = 0; i < kNumRejectKinds; ++i) {
    if (rejected[i] > 0) s += ", " + std::string(kKindNames[i]) + " " + std::to_string(rejected[i]);
  }
  return s;
}

}  // namespace canyon::server
