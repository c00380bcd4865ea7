// canyon's topics and the QoS of their writers and readers (docs/dds.md has the reasons).
//
//   rt/canyon/raw       RawEpoch_      key agent           reliable, volatile, keep last 10
//   rt/canyon/nav       NavData_       key source          reliable, transient local, keep last 1
//   rt/canyon/solution  Solution_      key agent           reliable, volatile, keep last 10
//   rt/canyon/status    ServerStatus_  key server          reliable, transient local, keep last 1
// (types canyon::msg::dds_::*; history per instance)
//
// Every writer's liveliness has a lease of 2 s, and every reader but the solutions' asks for
// the same, so that a reader notices within ~2 s that an agent (or the server) is gone. It is
// AUTOMATIC but for raw epochs, which are MANUAL_BY_TOPIC with the writer asserting it from a
// thread of its own every liveliness_announcement_s (participant.cc): Fast DDS 2.9 does not
// lapse a killed writer's AUTOMATIC liveliness while the reader hears from another writer of
// that kind (Fast DDS issue 4373, fixed in 2.10), so a server with several agents noticed a
// killed one only at the participant lease, 6 s.
// Topic names follow the ROS 2 mapping ("rt/" + the ROS topic /canyon/raw), so ROS 2 tools
// list the topics and, with message packages of the same types, read them.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace canyon::dds {

enum class Topic { kRaw, kNav, kSolution, kStatus };
std::string_view TopicName(Topic topic);  // "rt/canyon/raw", "rt/canyon/nav", ...
std::string_view TypeName(Topic topic);   // "canyon::msg::dds_::RawEpoch_", ...

// The largest QosOptions::max_agents accepted.
inline constexpr int kMaxAgentsLimit = 10000;

struct QosOptions {
  // Raw epochs and solutions kept per instance, for a reader that falls behind or a sample
  // repaired late: 10 epochs are 10 s at 1 Hz.
  int raw_history_depth = 10;
  int solution_history_depth = 10;
  // Instances a reader keeps at most (agents, on raw and on solution): the bound
  // on what a flood of made-up agent ids can make it hold.
  int max_agents = 256;
  // Liveliness (AUTOMATIC): a writer not heard of for this long is not alive.
  double liveliness_lease_s = 2.0;
  // How often a writer's liveliness and its reliable heartbeat are sent (< the lease).
  double liveliness_announcement_s = 0.5;
  double heartbeat_period_s = 0.5;
  // The solution writer's: Fast DDS 2.9 removes the samples every reader acknowledged (a
  // volatile writer) newest first, each by a linear search of its history, so the cost of an
  // acknowledgement grows with the square of what it covers; acknowledged every 50 ms, a
  // burst of a thousand agents' solutions comes in small batches.
  double solution_heartbeat_period_s = 0.05;

  // "" or the first invalid member.
  std::string Validate() const;
};

// The QoS of a writer / reader of `topic`; options must be valid (assert).
::eprosima::fastdds::dds::DataWriterQos WriterQos(Topic topic, const QosOptions& options = {});
::eprosima::fastdds::dds::DataReaderQos ReaderQos(Topic topic, const QosOptions& options = {});

}  // namespace canyon::dds
