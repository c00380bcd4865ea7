#include "canyon/dds/participant.h"

#include <array>
#include <atomic>
#include <cassert>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "canyon/msg/NavDataPubSubTypes.h"
#include "canyon/msg/RawEpochPubSubTypes.h"
#include "canyon/msg/ServerStatusPubSubTypes.h"
#include "canyon/msg/SolutionPubSubTypes.h"
#include "canyon/dds/validate.h"

namespace canyon::dds {

// Fast DDS declares a namespace `dds` of its own at global scope: inside canyon::dds it is
// always named in full.
namespace fdds = ::eprosima::fastdds::dds;
namespace frtps = ::eprosima::fastrtps;
using ReturnCode_t = ::eprosima::fastrtps::types::ReturnCode_t;

namespace {

// Participants one host can run per domain with loopback discovery: each sends its
// announcements to the well-known ports of participant ids 0..31 on 127.0.0.1
// (DDSI-RTPS 2.2, 9.6.1.1: port 7400 + 250 domain + 10 + 2 id).
constexpr std::uint32_t kMaxParticipantsPerHost = 32;

std::string Num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::string ReturnCodeName(const ReturnCode_t& rc) {
  static const char* kNames[] = {"RETCODE_OK",
                                 "RETCODE_ERROR",
                                 "RETCODE_UNSUPPORTED",
                                 "RETCODE_BAD_PARAMETER",
                                 "RETCODE_PRECONDITION_NOT_MET",
                                 "RETCODE_OUT_OF_RESOURCES",
                                 "RETCODE_NOT_ENABLED",
                                 "RETCODE_IMMUTABLE_POLICY",
                                 "RETCODE_INCONSISTENT_POLICY",
                                 "RETCODE_ALREADY_DELETED",
                                 "RETCODE_TIMEOUT",
                                 "RETCODE_NO_DATA",
                                 "RETCODE_ILLEGAL_OPERATION",
                                 "RETCODE_NOT_ALLOWED_BY_SECURITY"};
  const std::uint32_t v = rc();
  return v < std::size(kNames) ? kNames[v] : "return code " + std::to_string(v);
}

double ToSeconds(const frtps::rtps::Time_t& t) {
  return static_cast<double>(t.seconds()) + static_cast<double>(t.nanosec()) * 1e-9;
}

using HandleKey = std::array<std::uint8_t, 16>;
HandleKey KeyOf(const fdds::InstanceHandle_t& h) {
  HandleKey k{};
  std::memcpy(k.data(), h.value, k.size());
  return k;
}

// Message type -> topic, type support and key.
template <typename Msg>
struct Traits;
template <>
struct Traits<msg::RawEpoch> {
  static constexpr Topic kTopic = Topic::kRaw;
  using PubSub = msg::RawEpochPubSubType;
  static std::string Key(const msg::RawEpoch& m) { return m.agent_id().to_string(); }
};
template <>
struct Traits<msg::NavData> {
  static constexpr Topic kTopic = Topic::kNav;
  using PubSub = msg::NavDataPubSubType;
  static std::string Key(const msg::NavData& m) { return m.source_id().to_string(); }
};
template <>
struct Traits<msg::Solution> {
  static constexpr Topic kTopic = Topic::kSolution;
  using PubSub = msg::SolutionPubSubType;
  static std::string Key(const msg::Solution& m) { return m.agent_id().to_string(); }
};
template <>
struct Traits<msg::ServerStatus> {
  static constexpr Topic kTopic = Topic::kStatus;
  using PubSub = msg::ServerStatusPubSubType;
  static std::string Key(const msg::ServerStatus& m) { return m.server_id().to_string(); }
};

template <typename Predicate>
bool WaitUntil(double timeout_s, Predicate done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// ---- The agent filter --------------------------------------------------------------------------

// The agent id of a serialized sample whose first member is `string<255> agent_id`
// (Solution, RawEpoch): after the 4-byte encapsulation header (CDR or PL_CDR, big or little
// endian by its second byte), a 4-byte length that counts the terminating NUL, then the
// characters. nullopt when the payload is too short for what it claims.
std::optional<std::string_view> LeadingAgentId(const frtps::rtps::SerializedPayload_t& payload) {
  if (payload.data == nullptr || payload.length < 8) return std::nullopt;
  const std::uint8_t* d = payload.data;
  const bool little = (d[1] & 1) != 0;
  const std::uint32_t n = little ? (std::uint32_t{d[4]} | std::uint32_t{d[5]} << 8 |
                                    std::uint32_t{d[6]} << 16 | std::uint32_t{d[7]} << 24)
                                 : (std::uint32_t{d[7]} | std::uint32_t{d[6]} << 8 |
                                    std::uint32_t{d[5]} << 16 | std::uint32_t{d[4]} << 24);
  if (n == 0 || n > payload.length - 8) return std::nullopt;
  return std::string_view(reinterpret_cast<const char*>(d + 8), n - 1);
}

class AgentRangeFilter final : public fdds::IContentFilter {
 public:
  AgentRange range;
  bool evaluate(const SerializedPayload& payload,
                const FilterSampleInfo&,
                const GUID_t&) const override {
    const std::optional<std::string_view> id = LeadingAgentId(payload);
    return id && range.Contains(*id);
  }
};

std::string Unquoted(std::string_view p) {
  if (p.size() >= 2 && p.front() == '\'' && p.back() == '\'') p = p.substr(1, p.size() - 2);
  return std::string(p);
}

// Makes the filters of kAgentFilterClass, on the reader's side and on a writer's that
// matches a filtered reader. Stateless: one for the process.
class AgentRangeFilterFactory : public fdds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char* filter_class_name,
                                     const char* type_name,
                                     const fdds::TopicDataType*,
                                     const char* filter_expression,
                                     const ParameterSeq& parameters,
                                     fdds::IContentFilter*& filter_instance) override {
    if (std::string_view(filter_class_name) != kAgentFilterClass ||
        (std::string_view(type_name) != TypeName(Topic::kSolution) &&
         std::string_view(type_name) != TypeName(Topic::kRaw))) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    // A new filter of either expression, or (expression empty) new parameters for the one an
    // existing filter was made with.
    const std::string_view expression = filter_expression != nullptr ? filter_expression : "";
    std::size_t count = 0;  // the parameters the expression takes
    if (expression == "agent_id = %0") {
      count = 1;
    } else if (expression == "agent_id BETWEEN %0 AND %1") {
      count = 2;
    } else if (filter_instance != nullptr && expression.empty()) {
      count = static_cast<std::size_t>(parameters.length());
    }
    if (count < 1 || count > 2 || static_cast<std::size_t>(parameters.length()) != count) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    AgentRange range;
    range.first = Unquoted(parameters[0]);
    if (count == 2) range.last = Unquoted(parameters[1]);
    if (!range.Validate().empty()) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    auto* f = filter_instance != nullptr ? static_cast<AgentRangeFilter*>(filter_instance)
                                         : new AgentRangeFilter();
    f->range = std::move(range);
    filter_instance = f;
    return ReturnCode_t::RETCODE_OK;
  }

  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     fdds::IContentFilter* filter_instance) override {
    if (std::string_view(filter_class_name) != kAgentFilterClass) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    delete static_cast<AgentRangeFilter*>(filter_instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

AgentRangeFilterFactory& TheAgentFilterFactory() {
  static AgentRangeFilterFactory factory;  // outlives every participant (never destroyed early)
  return factory;
}

}  // namespace

std::string AgentRange::Validate() const {
  if (std::string e = ValidateId(first, "AgentRange::first"); !e.empty()) return e;
  if (last.empty()) return "";
  if (std::string e = ValidateId(last, "AgentRange::last"); !e.empty()) return e;
  if (last < first) return "AgentRange: last '" + last + "' sorts before first '" + first + "'";
  return "";
}

bool AgentRange::Contains(std::string_view id) const {
  if (last.empty()) return id == first;
  return id >= std::string_view(first) && id <= std::string_view(last);
}

std::string AgentRange::Expression() const {
  return last.empty() ? "agent_id = %0" : "agent_id BETWEEN %0 AND %1";
}

std::vector<std::string> AgentRange::Parameters() const {
  std::vector<std::string> p = {"'" + first + "'"};
  if (!last.empty()) p.push_back("'" + last + "'");
  return p;
}

// ---- Options and QoS -----------------------------------------------------------------------

std::string_view ToString(TransportMode mode) {
  switch (mode) {
    case TransportMode::kLoopback:
      return "loopback";
    case TransportMode::kAllInterfaces:
      return "all-interfaces";
  }
  return "?";
}

std::optional<TransportMode> TransportModeFromString(std::string_view name) {
  for (TransportMode m : {TransportMode::kLoopback, TransportMode::kAllInterfaces}) {
    if (ToString(m) == name) return m;
  }
  return std::nullopt;
}

std::string ParticipantOptions::Validate() const {
  if (!(domain_id >= 0 && domain_id <= kMaxDomainId)) {
    return "ParticipantOptions::domain_id = " + std::to_string(domain_id) + ", must be in [0, " +
           std::to_string(kMaxDomainId) + "]";
  }
  if (!(announcement_period_s > 0.0 && announcement_period_s < lease_duration_s)) {
    return "ParticipantOptions::announcement_period_s = " + Num(announcement_period_s) +
           ", must be in (0, lease_duration_s = " + Num(lease_duration_s) + ")";
  }
  if (!(lease_duration_s <= 3600.0)) {
    return "ParticipantOptions::lease_duration_s = " + Num(lease_duration_s) +
           ", must be at most 3600";
  }
  if (!profile_file.empty() && profile_name.empty()) {
    return "ParticipantOptions::profile_name: empty, must name a participant profile of " +
           profile_file;
  }
  if (const std::string q = qos.Validate(); !q.empty()) return "ParticipantOptions::qos: " + q;
  return "";
}

std::string LoopbackProfilePath() {
  return std::string(CANYON_DDS_PROFILES_DIR) + "/canyon-loopback.xml";
}

fdds::DomainParticipantQos MakeParticipantQos(const ParticipantOptions& options) {
  assert(options.Validate().empty());
  fdds::DomainParticipantQos q = fdds::PARTICIPANT_QOS_DEFAULT;
  q.name(options.name);
  auto& builtin = q.wire_protocol().builtin;
  builtin.discovery_config.leaseDuration = frtps::Duration_t(options.lease_duration_s);
  builtin.discovery_config.leaseDuration_announcementperiod =
      frtps::Duration_t(options.announcement_period_s);
  if (options.transport == TransportMode::kAllInterfaces) return q;  // Fast DDS's builtins

  // kLoopback, as dds/profiles/canyon-loopback.xml: shared memory for the data between
  // processes of this host, UDPv4 bound to 127.0.0.1 for discovery (and for data when shared
  // memory is not possible), nothing on any other interface.
  q.transport().use_builtin_transports = false;
  q.transport().user_transports.clear();
  // Fast DDS's shared memory defaults (a 512 kB segment per participant, 512 messages per
  // listening port) drop samples once a burst outruns the reader: a server's 6000 solutions
  // of 1000 agents (2.4 MB) at once, or 500 raw epochs (2 MB) from one publisher. A dropped
  // sample is repaired only after a heartbeat, late. The segment is shared memory, mapped
  // as it is used.
  auto shm = std::make_shared<::eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  shm->segment_size(kShmSegmentBytes);
  shm->port_queue_capacity(kShmPortQueueMessages);
  q.transport().user_transports.push_back(shm);
  auto udp = std::make_shared<::eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = kMaxParticipantsPerHost;
  q.transport().user_transports.push_back(udp);
  // Discovery by unicast only: the metatraffic unicast locator on 127.0.0.1 (its port, left
  // 0, becomes the well-known one of the domain and participant id), no metatraffic multicast
  // locator, and the initial peers 127.0.0.1 at the well-known ports of ids 0..31.
  frtps::rtps::Locator_t loopback;
  loopback.kind = LOCATOR_KIND_UDPv4;
  frtps::rtps::IPLocator::setIPv4(loopback, 127, 0, 0, 1);
  loopback.port = 0;
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(loopback);
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.initialPeersList.clear();
  builtin.initialPeersList.push_back(loopback);
  return q;
}

void SetIntraprocessDelivery(bool enabled) {
  // The factory reads the default XML profiles (which may carry library settings) once, on
  // first use: read them now so that they do not override this later.
  fdds::DomainParticipantFactory::get_instance()->load_profiles();
  frtps::LibrarySettingsAttributes settings;
  settings.intraprocess_delivery = enabled ? frtps::INTRAPROCESS_FULL : frtps::INTRAPROCESS_OFF;
  frtps::xmlparser::XMLProfileManager::library_settings(settings);
}

// ---- Participant ---------------------------------------------------------------------------

namespace detail {

struct ParticipantHandle {
  ParticipantOptions options;
  fdds::DomainParticipant* participant = nullptr;
  std::mutex mutex;
  std::map<Topic, fdds::Topic*> topics;

  ~ParticipantHandle() {
    if (participant == nullptr) return;
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }

  // The participant's one Topic object of Msg's topic (made on first use).
  template <typename Msg>
  Result<fdds::Topic*> TopicOf() {
    constexpr Topic kTopic = Traits<Msg>::kTopic;
    std::lock_guard<std::mutex> lock(mutex);
    Result<fdds::Topic*> out;
    if (const auto it = topics.find(kTopic); it != topics.end()) {
      out.value = it->second;
      return out;
    }
    fdds::TypeSupport type(new typename Traits<Msg>::PubSub());
    assert(type.get_type_name() == TypeName(kTopic));
    if (const ReturnCode_t rc = type.register_type(participant); rc != ReturnCode_t::RETCODE_OK) {
      out.error = std::string(TypeName(kTopic)) + ": register_type returned " + ReturnCodeName(rc);
      return out;
    }
    out.value = participant->create_topic(
        std::string(TopicName(kTopic)), type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (out.value == nullptr) {
      out.error = std::string(TopicName(kTopic)) + ": create_topic failed";
      return out;
    }
    topics.emplace(kTopic, out.value);
    return out;
  }
};

template <typename Msg>
struct WriterState {
  std::shared_ptr<ParticipantHandle> handle;
  fdds::Publisher* publisher = nullptr;
  fdds::DataWriter* writer = nullptr;

  // A writer of MANUAL_BY_TOPIC liveliness (qos.h: raw epochs) is asserted from here every
  // announcement period while the process runs, which gives it AUTOMATIC's meaning per
  // writer: see qos.h for why not AUTOMATIC itself.
  std::thread asserter;
  std::mutex mutex;
  std::condition_variable cv;
  bool stop = false;

  void StartAsserting(double period_s) {
    asserter = std::thread([this, period_s] {
      std::unique_lock<std::mutex> lock(mutex);
      while (!cv.wait_for(lock, std::chrono::duration<double>(period_s), [&] { return stop; })) {
        writer->assert_liveliness();
      }
    });
  }

  ~WriterState() {
    if (asserter.joinable()) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        stop = true;
      }
      cv.notify_all();
      asserter.join();
    }
    if (writer != nullptr) publisher->delete_datawriter(writer);
    if (publisher != nullptr) handle->participant->delete_publisher(publisher);
  }
};

template <typename Msg>
struct ReaderState : public fdds::DataReaderListener {
  std::shared_ptr<ParticipantHandle> handle;
  fdds::Subscriber* subscriber = nullptr;
  fdds::DataReader* reader = nullptr;
  fdds::ContentFilteredTopic* filtered_topic = nullptr;  // a filtered reader's, else null

  std::mutex mutex;
  std::vector<HandleKey> lost_writers;             // since the last Take
  std::map<std::string, HandleKey> writer_of_key;  // the writer each key was last heard from
  int lost_events = 0;

  ~ReaderState() override {
    if (reader != nullptr) {
      reader->set_listener(nullptr);
      subscriber->delete_datareader(reader);
    }
    if (subscriber != nullptr) handle->participant->delete_subscriber(subscriber);
    if (filtered_topic != nullptr) handle->participant->delete_contentfilteredtopic(filtered_topic);
  }

  // A writer lost its liveliness (not_alive + 1), or left while alive (alive - 1 alone).
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    const bool lapsed = s.not_alive_count_change > 0;
    const bool left_alive = s.alive_count_change < 0 && s.not_alive_count_change == 0;
    if (!lapsed && !left_alive) return;
    std::lock_guard<std::mutex> lock(mutex);
    lost_writers.push_back(KeyOf(s.last_publication_handle));
    ++lost_events;
  }
};

}  // namespace detail

Participant::Participant(std::shared_ptr<detail::ParticipantHandle> handle)
    : handle_(std::move(handle)) {}
Participant::~Participant() = default;

const ParticipantOptions& Participant::options() const { return handle_->options; }

Result<std::unique_ptr<Participant>> Participant::Create(const ParticipantOptions& options) {
  Result<std::unique_ptr<Participant>> out;
  out.error = options.Validate();
  if (!out.ok()) return out;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  auto handle = std::make_shared<detail::ParticipantHandle>();
  handle->options = options;
  if (!options.profile_file.empty()) {
    if (factory->load_XML_profiles_file(options.profile_file) != ReturnCode_t::RETCODE_OK) {
      out.error = options.profile_file + ": Fast DDS could not load it as an XML profiles file";
      return out;
    }
    handle->participant =
        factory->create_participant_with_profile(options.domain_id, options.profile_name);
  } else {
    handle->participant =
        factory->create_participant(options.domain_id, MakeParticipantQos(options));
  }
  if (handle->participant == nullptr) {
    const std::string how =
        options.profile_file.empty()
            ? "transport " + std::string(ToString(options.transport))
            : "profile '" + options.profile_name + "' of " + options.profile_file;
    out.error = "Fast DDS could not create a participant on domain " +
                std::to_string(options.domain_id) + " (" + how + "); its log on stderr says why";
    return out;
  }
  if (handle->participant->register_content_filter_factory(
          kAgentFilterClass, &TheAgentFilterFactory()) != ReturnCode_t::RETCODE_OK) {
    out.error = std::string("Fast DDS did not register the content filter ") + kAgentFilterClass;
    return out;
  }
  out.value.reset(new Participant(std::move(handle)));
  return out;
}

template <typename Msg>
Result<std::unique_ptr<Writer<Msg>>> Participant::CreateWriter() {
  Result<std::unique_ptr<Writer<Msg>>> out;
  Result<fdds::Topic*> topic = handle_->TopicOf<Msg>();
  if (!topic.ok()) {
    out.error = topic.error;
    return out;
  }
  auto state = std::make_unique<detail::WriterState<Msg>>();
  state->handle = handle_;
  state->publisher = handle_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (state->publisher != nullptr) {
    state->writer = state->publisher->create_datawriter(
        topic.value, WriterQos(Traits<Msg>::kTopic, handle_->options.qos));
  }
  if (state->writer == nullptr) {
    out.error = std::string(TopicName(Traits<Msg>::kTopic)) + ": create_datawriter failed";
    return out;
  }
  if (state->writer->get_qos().liveliness().kind == fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS) {
    state->StartAsserting(handle_->options.qos.liveliness_announcement_s);
  }
  out.value.reset(new Writer<Msg>(std::move(state)));
  return out;
}

template <typename Msg>
Result<std::unique_ptr<Reader<Msg>>> Participant::CreateReader() {
  return CreateReaderOf<Msg>(nullptr);
}

Result<std::unique_ptr<Reader<msg::Solution>>> Participant::CreateSolutionReader(
    const AgentRange& agents) {
  return CreateReaderOf<msg::Solution>(&agents);
}

template <typename Msg>
Result<std::unique_ptr<Reader<Msg>>> Participant::CreateReaderOf(const AgentRange* agents) {
  Result<std::unique_ptr<Reader<Msg>>> out;
  Result<fdds::Topic*> topic = handle_->TopicOf<Msg>();
  if (!topic.ok()) {
    out.error = topic.error;
    return out;
  }
  auto state = std::make_unique<detail::ReaderState<Msg>>();
  state->handle = handle_;
  fdds::TopicDescription* description = topic.value;
  if (agents != nullptr) {
    if (std::string e = agents->Validate(); !e.empty()) {
      out.error = std::string(TopicName(Traits<Msg>::kTopic)) + ": " + e;
      return out;
    }
    // Content filtered topics are named per participant: one name per reader.
    static std::atomic<unsigned> count{0};
    const std::string name =
        std::string(TopicName(Traits<Msg>::kTopic)) + "/agents-" + std::to_string(++count);
    state->filtered_topic = handle_->participant->create_contentfilteredtopic(
        name, topic.value, agents->Expression(), agents->Parameters(), kAgentFilterClass);
    if (state->filtered_topic == nullptr) {
      out.error = std::string(TopicName(Traits<Msg>::kTopic)) +
                  ": create_contentfilteredtopic failed for " + agents->Expression();
      return out;
    }
    description = state->filtered_topic;
  }
  state->subscriber = handle_->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (state->subscriber != nullptr) {
    state->reader =
        state->subscriber->create_datareader(description,
                                             ReaderQos(Traits<Msg>::kTopic, handle_->options.qos),
                                             state.get(),
                                             fdds::StatusMask::liveliness_changed());
  }
  if (state->reader == nullptr) {
    out.error = std::string(TopicName(Traits<Msg>::kTopic)) + ": create_datareader failed";
    return out;
  }
  out.value.reset(new Reader<Msg>(std::move(state)));
  return out;
}

// ---- Writer --------------------------------------------------------------------------------

template <typename Msg>
Writer<Msg>::Writer(std::unique_ptr<detail::WriterState<Msg>> state) : state_(std::move(state)) {}
template <typename Msg>
Writer<Msg>::~Writer() = default;

template <typename Msg>
std::string Writer<Msg>::Write(const Msg& sample) {
  // write() serializes the sample and does not change it; its signature takes void*.
  const ReturnCode_t rc = state_->writer->write(const_cast<Msg*>(&sample), fdds::HANDLE_NIL);
  if (rc == ReturnCode_t::RETCODE_OK) return "";
  return std::string(TopicName(Traits<Msg>::kTopic)) + ": write returned " + ReturnCodeName(rc);
}

template <typename Msg>
int Writer<Msg>::MatchedReaders() const {
  fdds::PublicationMatchedStatus status;
  state_->writer->get_publication_matched_status(status);
  return status.current_count;
}

template <typename Msg>
bool Writer<Msg>::WaitForReaders(int count, double timeout_s) const {
  return WaitUntil(timeout_s, [&] { return MatchedReaders() >= count; });
}

template <typename Msg>
bool Writer<Msg>::WaitForAcknowledgments(double timeout_s) const {
  return state_->writer->wait_for_acknowledgments(frtps::Duration_t(timeout_s)) ==
         ReturnCode_t::RETCODE_OK;
}

// ---- Reader --------------------------------------------------------------------------------

template <typename Msg>
Reader<Msg>::Reader(std::unique_ptr<detail::ReaderState<Msg>> state) : state_(std::move(state)) {}
template <typename Msg>
Reader<Msg>::~Reader() = default;

template <typename Msg>
Taken<Msg> Reader<Msg>::Take() {
  Taken<Msg> out;
  detail::ReaderState<Msg>& s = *state_;
  Msg data;
  fdds::SampleInfo info;
  std::vector<std::pair<std::string, HandleKey>> heard;
  while (s.reader->take_next_sample(&data, &info) == ReturnCode_t::RETCODE_OK) {
    // Samples without valid data only tell an instance's state; liveliness comes from the
    // listener.
    if (!info.valid_data) continue;
    heard.emplace_back(Traits<Msg>::Key(data), KeyOf(info.publication_handle));
    out.samples.push_back(Sample<Msg>{
        std::move(data), ToSeconds(info.source_timestamp), ToSeconds(info.reception_timestamp)});
    data = Msg{};
  }
  // Samples first, then the writers lost: a writer that wrote and died before this call
  // still has its keys reported.
  std::lock_guard<std::mutex> lock(s.mutex);
  for (auto& [key, writer] : heard) s.writer_of_key[key] = writer;
  for (const HandleKey& writer : s.lost_writers) {
    for (auto it = s.writer_of_key.begin(); it != s.writer_of_key.end();) {
      if (it->second == writer) {
        out.lost.push_back(it->first);
        it = s.writer_of_key.erase(it);
      } else {
        ++it;
      }
    }
  }
  s.lost_writers.clear();
  return out;
}

template <typename Msg>
bool Reader<Msg>::WaitForData(double timeout_s) {
  // Woken by the sample's arrival (a condition variable in Fast DDS), not by polling: a
  // poll's period was added to every hop of the live system.
  if (state_->reader->get_unread_count() > 0) return true;
  if (!(timeout_s > 0.0)) return false;
  return state_->reader->wait_for_unread_message(frtps::Duration_t(timeout_s)) ||
         state_->reader->get_unread_count() > 0;
}

template <typename Msg>
int Reader<Msg>::MatchedWriters() const {
  fdds::SubscriptionMatchedStatus status;
  state_->reader->get_subscription_matched_status(status);
  return status.current_count;
}

template <typename Msg>
LivelinessCounts Reader<Msg>::Liveliness() const {
  fdds::LivelinessChangedStatus status;
  state_->reader->get_liveliness_changed_status(status);
  LivelinessCounts c;
  c.alive = status.alive_count;
  c.not_alive = status.not_alive_count;
  std::lock_guard<std::mutex> lock(state_->mutex);
  c.lost_events = state_->lost_events;
  return c;
}

// The four message types, instantiated here so that Fast DDS stays out of the callers'
// template code.
#define CANYON_DDS_INSTANTIATE(Msg)                                               \
  template class Writer<Msg>;                                                     \
  template class Reader<Msg>;                                                     \
  template Result<std::unique_ptr<Writer<Msg>>> Participant::CreateWriter<Msg>(); \
  template Result<std::unique_ptr<Reader<Msg>>> Participant::CreateReader<Msg>();
CANYON_DDS_INSTANTIATE(msg::RawEpoch)
CANYON_DDS_INSTANTIATE(msg::NavData)
CANYON_DDS_INSTANTIATE(msg::Solution)
CANYON_DDS_INSTANTIATE(msg::ServerStatus)
#undef CANYON_DDS_INSTANTIATE

}  // namespace canyon::dds
