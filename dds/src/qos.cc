#include "canyon/dds/qos.h"

#include <cassert>
#include <sstream>

namespace canyon::dds {
namespace {

namespace fdds = ::eprosima::fastdds::dds;
using ::eprosima::fastrtps::Duration_t;

std::string Num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// What a writer and a reader of one topic share.
struct TopicPolicy {
  fdds::DurabilityQosPolicyKind durability = fdds::VOLATILE_DURABILITY_QOS;
  int depth = 1;          // keep last, per instance
  int max_instances = 1;  // per reader (and writer)
};

TopicPolicy PolicyOf(Topic topic, const QosOptions& o) {
  switch (topic) {
    case Topic::kRaw:
      return {fdds::VOLATILE_DURABILITY_QOS, o.raw_history_depth, o.max_agents};
    case Topic::kNav:
      return {fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1, 16};
    case Topic::kSolution:
      // One instance per agent (a sample holds all its methods).
      return {fdds::VOLATILE_DURABILITY_QOS, o.solution_history_depth, o.max_agents};
    case Topic::kStatus:
      return {fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1, 16};
  }
  return {};
}

// Fills the policies common to DataWriterQos and DataReaderQos.
template <typename Qos>
void Fill(Qos& q, const TopicPolicy& p, const QosOptions& o) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = p.durability;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = p.depth;
  q.resource_limits().max_instances = p.max_instances;
  q.resource_limits().max_samples_per_instance = p.depth;
  q.resource_limits().max_samples = p.max_instances * p.depth;
  // Bounded types are preallocated at their largest size (about 100 kB for a raw epoch,
  // 700 kB for navigation data): allocate a few up front and grow on demand.
  q.resource_limits().allocated_samples = p.depth;
  q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = Duration_t(o.liveliness_lease_s);
  q.endpoint().history_memory_policy =
      ::eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  // Only the transports of the participant (shared memory, loopback UDP) carry samples.
  q.data_sharing().off();
}

}  // namespace

std::string_view TopicName(Topic topic) {
  switch (topic) {
    case Topic::kRaw:
      return "rt/canyon/raw";
    case Topic::kNav:
      return "rt/canyon/nav";
    case Topic::kSolution:
      return "rt/canyon/solution";
    case Topic::kStatus:
      return "rt/canyon/status";
  }
  return "";
}

std::string_view TypeName(Topic topic) {
  switch (topic) {
    case Topic::kRaw:
      return "canyon::msg::dds_::RawEpoch_";
    case Topic::kNav:
      return "canyon::msg::dds_::NavData_";
    case Topic::kSolution:
      return "canyon::msg::dds_::Solution_";
    case Topic::kStatus:
      return "canyon::msg::dds_::ServerStatus_";
  }
  return "";
}

std::string QosOptions::Validate() const {
  if (!(raw_history_depth >= 1 && raw_history_depth <= 1000)) {
    return "QosOptions::raw_history_depth = " + std::to_string(raw_history_depth) +
           ", must be in [1, 1000]";
  }
  if (!(solution_history_depth >= 1 && solution_history_depth <= 1000)) {
    return "QosOptions::solution_history_depth = " + std::to_string(solution_history_depth) +
           ", must be in [1, 1000]";
  }
  if (!(max_agents >= 1 && max_agents <= kMaxAgentsLimit)) {
    return "QosOptions::max_agents = " + std::to_string(max_agents) + ", must be in [1, " +
           std::to_string(kMaxAgentsLimit) + "]";
  }
  if (!(liveliness_lease_s > 0.0 && liveliness_lease_s <= 3600.0)) {
    return "QosOptions::liveliness_lease_s = " + Num(liveliness_lease_s) + ", must be in (0, 3600]";
  }
  if (!(liveliness_announcement_s > 0.0 && liveliness_announcement_s < liveliness_lease_s)) {
    return "QosOptions::liveliness_announcement_s = " + Num(liveliness_announcement_s) +
           ", must be in (0, liveliness_lease_s)";
  }
  if (!(heartbeat_period_s > 0.0 && heartbeat_period_s <= 60.0)) {
    return "QosOptions::heartbeat_period_s = " + Num(heartbeat_period_s) + ", must be in (0, 60]";
  }
  if (!(solution_heartbeat_period_s > 0.0 && solution_heartbeat_period_s <= 60.0)) {
    return "QosOptions::solution_heartbeat_period_s = " + Num(solution_heartbeat_period_s) +
           ", must be in (0, 60]";
  }
  return "";
}

fdds::DataWriterQos WriterQos(Topic topic, const QosOptions& options) {
  assert(options.Validate().empty());
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  const TopicPolicy p = PolicyOf(topic, options);
  Fill(q, p, options);
  if (p.max_instances > 16) {
    // A reliable writer keeps, per matched reader, a list of the samples that reader has not
    // acknowledged yet, which Fast DDS 2.9 reserves at allocated_samples entries and grows
    // one entry at a time beyond, copying the list (ReaderProxy::add_change): with a burst
    // of thousands of samples per second (the solutions of every agent at once) that copying
    // took 2/3 of the server's time at 600 agents and never caught up (a reader that falls
    // behind makes the list longer than any reservation short of the whole history). Room
    // for every sample the history can hold avoids it: 72 bytes an entry per matched reader,
    // reserved as address space and resident only as far as the backlog reaches (an idle
    // server is 81 MB with 256 agents and with 2048). Payloads are then allocated at the
    // size a sample needs when first used and reused (a few hundred bytes for a solution),
    // not preallocated at the type's largest size for every reserved sample.
    q.resource_limits().allocated_samples = p.max_instances * p.depth;
    q.endpoint().history_memory_policy =
        ::eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  }
  if (topic == Topic::kSolution) {
    // A keep-last history is "full" once every instance has its depth of samples (after 10
    // epochs here), and from then on Fast DDS sends a heartbeat to every reader after every
    // sample (15 % of the server's time at 1000 agents): the periodic heartbeat is enough
    // for a server that runs on. Not for raw epochs: an agent that writes its last epoch and
    // leaves at once must announce it with the sample, not half a second later.
    q.reliable_writer_qos().disable_heartbeat_piggyback = true;
    // Written from the caller's thread, every solution went out as a message of its own (a
    // shared-memory buffer and a wake-up of the reader each); Fast DDS's sending thread packs
    // the samples written meanwhile into messages of up to 64 kB.
    q.publish_mode().kind = fdds::ASYNCHRONOUS_PUBLISH_MODE;
  }
  q.liveliness().announcement_period = Duration_t(options.liveliness_announcement_s);
  if (topic == Topic::kRaw) q.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  // Reliable repair: a lost fragment is asked for within one heartbeat period.
  q.reliable_writer_qos().times.heartbeatPeriod =
      Duration_t(topic == Topic::kSolution ? options.solution_heartbeat_period_s
                                           : options.heartbeat_period_s);
  return q;
}

fdds::DataReaderQos ReaderQos(Topic topic, const QosOptions& options) {
  assert(options.Validate().empty());
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  Fill(q, PolicyOf(topic, options), options);
  if (topic == Topic::kRaw) q.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  if (topic == Topic::kSolution) {
    // With a finite lease, Fast DDS renews the writer's lease on every sample received (a
    // timer restarted under the liveliness manager's lock: 14 % of the time of a reader of
    // 500 agents' solutions). An agent does not act on the server's liveliness through its
    // solutions; the status topic keeps the lease for whoever watches the server.
    q.liveliness().lease_duration = ::eprosima::fastrtps::c_TimeInfinite;
  }
  return q;
}

}  // namespace canyon::dds
