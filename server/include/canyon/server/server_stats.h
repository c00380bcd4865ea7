// What the live server counts: samples by what became of them, agents, epochs, solutions, and
// latency percentiles over a sliding window (docs/live.md, "What is counted").
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace canyon::server {

// Why a sample was dropped. The first five are the kinds of dds::ValidateRawEpoch's reasons
// (ClassifyRejection); late and duplicate come from the assembly; invalid-nav is a navigation
// message that failed dds::ValidateNavData.
enum class RejectKind : std::uint8_t {
  kInvalidId,            // agent_id: empty, too long, characters outside [A-Za-z0-9._-]
  kStale,                // rx_time more than the limit behind the newest accepted time tag
  kAhead,                // ... ahead of it
  kInvalidTime,          // rx_time outside the week (week, ns of week)
  kTooManyMeasurements,  // more measurements than a UBX-RXM-RAWX can hold
  kNonFinite,            // NaN or infinity in a field
  kInvalidMeasurement,   // a value out of its bounds, an unknown satellite or signal, twice
  kLate,                 // its epoch was processed already
  kDuplicate,            // the same agent and time tag again
  kInvalidNav,           // a navigation message that failed validation
};
inline constexpr std::size_t kNumRejectKinds = 10;
// "invalid-id", "stale", "ahead", "invalid-time", "too-many-measurements", "non-finite",
// "invalid-measurement", "late", "duplicate", "invalid-nav".
std::string_view ToString(RejectKind kind);
std::optional<RejectKind> RejectKindFromString(std::string_view name);

// The kind of a reason dds::ValidateRawEpoch gave (validate.h), from the field it names first
// and what it says: "agent_id: ..." is kInvalidId, "rx_time: -86400 s from the reference time
// ..." kStale (kAhead when positive), "measurements: 500 entries ..." kTooManyMeasurements,
// "... = nan, must be finite" kNonFinite, the rest kInvalidMeasurement.
RejectKind ClassifyRejection(std::string_view reason);

// The latest `capacity` values of a latency and their percentiles (exact over the window).
class LatencyWindow {
 public:
  explicit LatencyWindow(std::size_t capacity = 4096);
  void Add(double latency_s);
  std::size_t size() const { return values_.size(); }
  std::uint64_t total() const { return total_; }  // values added since the start
  // The p-th percentile (p in [0, 100]) by the nearest-rank method over the window; 0 when
  // empty.
  double Percentile(double p) const;
  double Max() const;  // over the window; 0 when empty

 private:
  std::size_t capacity_;
  std::vector<double> values_;  // a ring once full
  std::size_t next_ = 0;
  std::uint64_t total_ = 0;
};

// The server's counters. Not thread-safe: the server guards it with a mutex.
struct ServerStats {
  std::uint64_t raw_received = 0;  // raw epoch samples taken from DDS
  std::uint64_t raw_accepted = 0;  // valid, neither late nor a duplicate
  std::uint64_t nav_received = 0;
  std::uint64_t nav_accepted = 0;
  std::array<std::uint64_t, kNumRejectKinds> rejected{};  // by RejectKind
  std::string last_rejection;                             // "<kind>: <reason>"

  std::uint64_t agents_joined = 0;  // joins, including rejoins after a loss
  std::uint64_t agents_lost = 0;    // losses of alive agents (liveliness)

  std::uint64_t epochs_processed = 0;
  std::uint64_t epochs_incomplete =
      0;                           // released by deadline, overflow or flush with agents missing
  std::uint64_t agent_epochs = 0;  // agent samples solved
  std::uint64_t solutions_published = 0;  // messages: one per agent epoch, every method in it
  std::uint64_t solution_write_failures = 0;
  std::uint64_t solve_failures = 0;  // the solver threw; the epoch's agents got nothing
  std::uint64_t status_published = 0;

  // Per agent epoch: its solutions written minus the DDS sample's reception timestamp (the
  // server's part), and minus its source timestamp (end to end, on one host's clock).
  LatencyWindow latency_from_reception;
  LatencyWindow latency_from_source;

  std::uint64_t Rejected(RejectKind k) const { return rejected[static_cast<std::size_t>(k)]; }
  std::uint64_t TotalRejected() const;  // every raw sample dropped (not invalid-nav)
  // Counts a rejection of `kind` with its reason.
  void Reject(RejectKind kind, const std::string& reason);
  // "received 12, accepted 8, invalid-id 2, non-finite 1, duplicate 1" (kinds with a count).
  std::string CountsLine() const;
};

}  // namespace canyon::server
