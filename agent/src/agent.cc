#include "canyon/agent/agent.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

namespace canyon::agent {

std::string AgentOptions::Validate() const {
  if (!(speed > 0.0 && std::isfinite(speed))) {
    return "AgentOptions::speed = " + std::to_string(speed) + ", must be > 0";
  }
  if (!(linger_s >= 0.0 && std::isfinite(linger_s))) {
    return "AgentOptions::linger_s = " + std::to_string(linger_s) + ", must be >= 0 (s)";
  }
  if (!(poll_s > 0.0 && poll_s <= 1.0)) {
    return "AgentOptions::poll_s = " + std::to_string(poll_s) + ", must be in (0, 1] s";
  }
  return participant.Validate();
}

double NowUnix_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double DueUnix_s(double start_unix_s,
                 const gnss::GpsTime& t0,
                 const gnss::GpsTime& t,
                 double speed) {
  return start_unix_s + (t - t0) / speed;
}

std::unique_ptr<Agent> Agent::Create(const AgentOptions& options,
                                     AgentMessages messages,
                                     std::unique_ptr<SolutionCollector> collector,
                                     std::string* error) {
  if (std::string invalid = options.Validate(); !invalid.empty()) {
    *error = std::move(invalid);
    return nullptr;
  }
  std::unique_ptr<Agent> a(new Agent());
  a->options_ = options;
  a->messages_ = std::move(messages);
  a->collector_ = std::move(collector);
  auto participant = dds::Participant::Create(options.participant);
  if (!participant.ok()) {
    *error = "DDS participant: " + participant.error;
    return nullptr;
  }
  a->participant_ = std::move(participant.value);
  auto nav = a->participant_->CreateWriter<msg::NavData>();
  auto raw = a->participant_->CreateWriter<msg::RawEpoch>();
  // Its own solutions only: the server's writer filters for it (dds::AgentRange), so an agent
  // among a thousand does not receive (and drop) the other 999's.
  auto solutions = a->participant_->CreateSolutionReader({options.agent_id, ""});
  for (const std::string* e : {&nav.error, &raw.error, &solutions.error}) {
    if (!e->empty()) {
      *error = *e;
      return nullptr;
    }
  }
  a->nav_writer_ = std::move(nav.value);
  a->raw_writer_ = std::move(raw.value);
  a->solution_reader_ = std::move(solutions.value);
  return a;
}

Agent::~Agent() = default;

std::string Agent::PublishNav() { return nav_writer_->Write(messages_.nav); }

bool Agent::ServerMatched() const {
  return raw_writer_->MatchedReaders() >= 1 && nav_writer_->MatchedReaders() >= 1 &&
         solution_reader_->MatchedWriters() >= 1;
}

void Agent::TakeSolutions() {
  dds::Taken<msg::Solution> taken = solution_reader_->Take();
  if (!collector_) return;
  for (const dds::Sample<msg::Solution>& s : taken.samples) collector_->Add(s.data);
}

template <typename Done>
void Agent::PollUntil(double until_unix_s, const std::atomic<bool>& stop, Done done) {
  for (;;) {
    TakeSolutions();
    if (stop.load() || done()) return;
    const double left_s = until_unix_s - NowUnix_s();
    if (left_s <= 0.0) return;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(left_s, options_.poll_s)));
  }
}

bool Agent::WaitForServer(double timeout_s, const std::atomic<bool>& stop) {
  PollUntil(NowUnix_s() + timeout_s, stop, [&] { return ServerMatched(); });
  return ServerMatched();
}

PublishReport Agent::Run(double start_unix_s, const std::atomic<bool>& stop) {
  PublishReport r;
  r.epochs = messages_.epochs.size();
  r.start_unix_s = start_unix_s;
  if (messages_.epochs.empty()) return r;
  const gnss::GpsTime t0 = messages_.times.front();
  for (std::size_t k = 0; k < messages_.epochs.size(); ++k) {
    const double due_s = DueUnix_s(start_unix_s, t0, messages_.times[k], options_.speed);
    PollUntil(due_s, stop, [] { return false; });
    if (stop.load()) {
      r.stopped = true;
      return r;
    }
    const double late_s = NowUnix_s() - due_s;
    r.max_late_s = std::max(r.max_late_s, late_s);
    if (late_s > kLateEpoch_s) ++r.late_epochs;
    if (std::string e = raw_writer_->Write(messages_.epochs[k]); e.empty()) {
      ++r.published;
    } else {
      ++r.write_failures;
      if (r.first_write_error.empty()) {
        r.first_write_error = "epoch " + std::to_string(k) + ": " + std::move(e);
      }
    }
  }
  r.acknowledged = raw_writer_->WaitForAcknowledgments(kAcknowledgmentWait_s);
  // The last solutions: every method's of the last epoch, or linger_s.
  const gnss::GpsTime last = messages_.times.back();
  const double linger_start_s = NowUnix_s();
  const auto complete = [&] { return collector_ && collector_->Complete(last); };
  PollUntil(linger_start_s + options_.linger_s, stop, complete);
  r.linger_s = NowUnix_s() - linger_start_s;
  r.last_epoch_complete = complete();
  r.stopped = stop.load() && !r.last_epoch_complete;
  return r;
}

SolutionCounts Agent::solution_counts() const {
  return collector_ ? collector_->counts() : SolutionCounts{};
}

std::string Agent::CloseFiles() { return collector_ ? collector_->Close() : ""; }

}  // namespace canyon::agent
