// A DDS participant on canyon's topics, with typed writers and readers (the QoS of qos.h).
//
// Transport: by default traffic stays on the host (TransportMode::kLoopback): shared memory,
// plus UDPv4 on 127.0.0.1 only, with discovery by unicast to 127.0.0.1 (no multicast on any
// interface). The same configuration ships as the XML profile dds/profiles/canyon-loopback.xml
// for other Fast DDS programs. Real deployments across hosts choose
// TransportMode::kAllInterfaces explicitly: Fast DDS's builtin transports (shared memory and
// UDPv4 on every interface, multicast discovery on 239.255.0.1). docs/dds.md has the details.
//
// Ownership: a Participant, and every Writer and Reader made from it, share the underlying
// DomainParticipant: it is deleted when the last of them goes, so none can dangle.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "canyon/dds/convert.h"
#include "canyon/dds/qos.h"
#include "canyon/msg/NavData.h"
#include "canyon/msg/RawEpoch.h"
#include "canyon/msg/ServerStatus.h"
#include "canyon/msg/Solution.h"

namespace canyon::dds {

enum class TransportMode { kLoopback, kAllInterfaces };
std::string_view ToString(TransportMode mode);  // "loopback", "all-interfaces"
std::optional<TransportMode> TransportModeFromString(std::string_view name);

// RTPS ports are 7400 + 250 * domain + offsets (DDSI-RTPS 2.2, 9.6.1.1): above domain 232 the
// user unicast port of participant 0 passes 65535.
inline constexpr int kMaxDomainId = 232;

// The shared-memory transport of TransportMode::kLoopback (and of the XML profile): a segment
// of 8 MiB per participant and 8192 messages per listening port (docs/dds.md, "Load").
inline constexpr std::uint32_t kShmSegmentBytes = 8u << 20;
inline constexpr std::uint32_t kShmPortQueueMessages = 8192;

struct ParticipantOptions {
  int domain_id = 0;
  TransportMode transport = TransportMode::kLoopback;
  std::string name = "canyon";
  // Participant liveliness (discovery): a participant silent for this long is removed, with
  // its writers. The writers' own liveliness (QosOptions) notices a lost agent sooner.
  double lease_duration_s = 6.0;
  double announcement_period_s = 1.0;
  // Empty: the QoS is built in code (MakeParticipantQos). Else an XML profiles file (such as
  // LoopbackProfilePath()) and the participant profile in it to use; `transport`,
  // `lease_duration_s` and `announcement_period_s` are then the file's business.
  std::string profile_file;
  std::string profile_name = "canyon_loopback";
  QosOptions qos;

  // "" or the first invalid member, e.g. "ParticipantOptions::domain_id = 300, must be in
  // [0, 232]".
  std::string Validate() const;
};

// The shipped loopback profile, dds/profiles/canyon-loopback.xml.
std::string LoopbackProfilePath();

// The participant QoS of `options` built in code: the XML profile's configuration for
// kLoopback, Fast DDS's builtin transports for kAllInterfaces. options must be valid (assert).
::eprosima::fastdds::dds::DomainParticipantQos MakeParticipantQos(
    const ParticipantOptions& options);

// Fast DDS hands samples between participants of one process over directly, without any
// transport, unless told otherwise. Tests that must exercise the transports call this with
// false before they create participants. Process-wide.
void SetIntraprocessDelivery(bool enabled);

namespace detail {
struct ParticipantHandle;
template <typename Msg>
struct WriterState;
template <typename Msg>
struct ReaderState;
}  // namespace detail

// A typed writer of one of canyon's topics (Msg: msg::RawEpoch, msg::NavData, msg::Solution,
// msg::ServerStatus).
template <typename Msg>
class Writer {
 public:
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // "" or why the sample was not written ("rt/canyon/raw: write returned RETCODE_TIMEOUT").
  std::string Write(const Msg& sample);
  int MatchedReaders() const;
  // True once at least `count` readers are matched; false after timeout_s.
  bool WaitForReaders(int count, double timeout_s) const;
  // True once every matched reliable reader has acknowledged every sample written so far;
  // false after timeout_s. A process that exits right after its last write calls it first:
  // deleting a writer does not wait for its samples to be delivered.
  bool WaitForAcknowledgments(double timeout_s) const;

 private:
  friend class Participant;
  explicit Writer(std::unique_ptr<detail::WriterState<Msg>> state);
  std::unique_ptr<detail::WriterState<Msg>> state_;
};

// One received sample and when it was written and received (UTC seconds since 1970, the
// writer's and this host's clocks).
template <typename Msg>
struct Sample {
  Msg data;
  double source_time_s = 0.0;
  double reception_time_s = 0.0;
};

template <typename Msg>
struct Taken {
  std::vector<Sample<Msg>> samples;
  // Keys (agent, source or server ids) whose writer lost its liveliness or left since the last
  // Take, e.g. an agent that crashed or lost its link: noticed within the liveliness lease.
  std::vector<std::string> lost;
};

// What the reader knows of its writers' liveliness (DDS LIVELINESS_CHANGED status).
struct LivelinessCounts {
  int alive = 0;        // writers alive now
  int not_alive = 0;    // matched writers whose liveliness lapsed
  int lost_events = 0;  // times a writer lost its liveliness or left, since the reader started
};

template <typename Msg>
class Reader {
 public:
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Every sample received since the last call, and the keys lost meanwhile.
  Taken<Msg> Take();
  // True when samples are waiting; waits up to timeout_s for one.
  bool WaitForData(double timeout_s);
  int MatchedWriters() const;
  LivelinessCounts Liveliness() const;

 private:
  friend class Participant;
  explicit Reader(std::unique_ptr<detail::ReaderState<Msg>> state);
  std::unique_ptr<detail::ReaderState<Msg>> state_;
};

// The agents whose solutions a filtered reader takes (Participant::CreateSolutionReader): the
// ids from `first` to `last` in byte order, both included; `last` empty: `first` alone.
struct AgentRange {
  std::string first;
  std::string last;

  // "" or why not: ids that validate (validate.h), last not before first.
  std::string Validate() const;
  bool Contains(std::string_view id) const;
  // The filter expression and its parameters, in the DDS SQL form (DDS 1.4, Annex B):
  // "agent_id = %0" or "agent_id BETWEEN %0 AND %1", string parameters in quotes.
  std::string Expression() const;
  std::vector<std::string> Parameters() const;
};

// The name of canyon's content filter class (registered on every Participant): Fast DDS's
// builtin SQL filter needs type objects, which the generated types do not carry, and a
// writer filters for a reader only with a filter class registered on its own side too, so
// that a filtered-out sample never leaves the writer's process.
inline constexpr const char* kAgentFilterClass = "CANYON_AGENT_RANGE";

class Participant {
 public:
  // The participant, or why it could not be made (invalid options, an unreadable profile, a
  // port that could not be opened).
  static Result<std::unique_ptr<Participant>> Create(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // A writer / reader on Msg's topic with the QoS of qos.h (options.qos).
  template <typename Msg>
  Result<std::unique_ptr<Writer<Msg>>> CreateWriter();
  template <typename Msg>
  Result<std::unique_ptr<Reader<Msg>>> CreateReader();
  // A reader of rt/canyon/solution that takes only the solutions of `agents`, through a
  // content filtered topic: the server's writer sends it nothing else (an agent does not
  // receive every other agent's solutions).
  Result<std::unique_ptr<Reader<msg::Solution>>> CreateSolutionReader(const AgentRange& agents);

  const ParticipantOptions& options() const;

 private:
  explicit Participant(std::shared_ptr<detail::ParticipantHandle> handle);
  template <typename Msg>
  Result<std::unique_ptr<Reader<Msg>>> CreateReaderOf(const AgentRange* agents);
  std::shared_ptr<detail::ParticipantHandle> handle_;
};

}  // namespace canyon::dds
