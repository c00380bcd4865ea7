// Real publish/subscribe over the loopback transport (dds/participant.h): between two
// participants of this process (with Fast DDS's in-process shortcut off, so that the samples go
// through shared memory and UDP), and with a second process that the test starts, stops and
// ends. Each test process holds a domain id of its own (dds_test_support.h).
#include "canyon/dds/participant.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "canyon/dds/validate.h"
#include "dds_test_support.h"

namespace canyon::dds {
namespace {

namespace fdds = ::eprosima::fastdds::dds;
const auto kOk = ::eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---- The second process ------------------------------------------------------------------
// The test binary run again with CANYON_DDS_TEST_CHILD="<domain> <agent id>": before gtest
// starts, it publishes raw epochs of that agent every 100 ms on the loopback transport until
// SIGTERM (or 30 s), then deletes its participant and exits.

volatile sig_atomic_t g_child_stop = 0;

void RunChild(const char* spec) {
  std::istringstream in(spec);
  int domain = 0;
  std::string agent;
  in >> domain >> agent;
  signal(SIGTERM, [](int) { g_child_stop = 1; });
  ParticipantOptions o;
  o.domain_id = domain;
  o.name = "canyon-test-child";
  auto p = Participant::Create(o);
  if (!p.ok()) _exit(2);
  auto w = p.value->CreateWriter<msg::RawEpoch>();
  if (!w.ok()) _exit(3);
  const Clock::time_point t0 = Clock::now();
  std::uint64_t n = 0;
  while (!g_child_stop && SecondsSince(t0) < 30.0) {
    if (!w.value->Write(testing::SyntheticRawEpoch(agent, 12, n++)).empty()) _exit(4);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  w.value.reset();
  p.value.reset();
}

const bool kIsChild = [] {
  const char* spec = std::getenv("CANYON_DDS_TEST_CHILD");
  if (spec == nullptr) return false;
  RunChild(spec);
  _exit(0);
}();

// Starts this binary as the child; -1 on failure.
pid_t StartChild(int domain, const std::string& agent) {
  const std::string env = "CANYON_DDS_TEST_CHILD=" + std::to_string(domain) + " " + agent;
  std::vector<char*> envp;
  for (char** e = environ; *e != nullptr; ++e) envp.push_back(*e);
  envp.push_back(const_cast<char*>(env.c_str()));
  envp.push_back(nullptr);
  char self[] = "/proc/self/exe";
  char* argv[] = {self, nullptr};
  const pid_t pid = fork();
  if (pid == 0) {
    // Not the parent's sockets (Fast DDS opens them without close-on-exec): only its own.
    close_range(3, ~0U, 0);
    execve(self, argv, envp.data());
    _exit(127);
  }
  return pid;
}

// Waits up to timeout_s for the child to exit; its exit code, or -1 (then it is killed).
int StopChild(pid_t pid, double timeout_s) {
  kill(pid, SIGCONT);
  kill(pid, SIGTERM);
  const Clock::time_point t0 = Clock::now();
  int status = 0;
  while (SecondsSince(t0) < timeout_s) {
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

// ---- Sockets -----------------------------------------------------------------------------

// The inodes of the sockets process `pid` holds.
std::set<std::string> SocketInodes(pid_t pid) {
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& fd :
       std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
    const std::string target = std::filesystem::read_symlink(fd.path(), ec).string();
    if (target.rfind("socket:[", 0) == 0) out.insert(target.substr(8, target.size() - 9));
  }
  return out;
}

// The local addresses ("0100007F:1CF2", /proc/net/udp's form) of `pid`'s sockets in one of
// /proc/<pid>/net/{udp,udp6,tcp,tcp6}.
std::vector<std::string> LocalAddresses(pid_t pid, const std::string& table) {
  const std::set<std::string> inodes = SocketInodes(pid);
  std::ifstream in("/proc/" + std::to_string(pid) + "/net/" + table);
  std::string line;
  std::getline(in, line);  // column titles
  std::vector<std::string> out;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string x; fields >> x;) f.push_back(x);
    if (f.size() > 9 && inodes.count(f[9])) out.push_back(f[1]);
  }
  return out;
}

// "127.0.0.1:7410" from "0100007F:1CF2".
std::string Readable(const std::string& hex) {
  const unsigned long ip = std::stoul(hex.substr(0, 8), nullptr, 16);
  const unsigned long port = std::stoul(hex.substr(9), nullptr, 16);
  return std::to_string(ip & 0xff) + "." + std::to_string((ip >> 8) & 0xff) + "." +
         std::to_string((ip >> 16) & 0xff) + "." + std::to_string(ip >> 24) + ":" +
         std::to_string(port);
}

// Every socket of `pid` is UDP over IPv4 bound to 127.0.0.1 (none on 0.0.0.0, none IPv6, no
// TCP); returns them readable.
std::vector<std::string> ExpectLoopbackOnly(pid_t pid) {
  std::vector<std::string> readable;
  for (const std::string& a : LocalAddresses(pid, "udp")) {
    EXPECT_EQ(a.substr(0, 8), "0100007F")
        << "pid " << pid << " has a UDP socket on " << Readable(a);
    readable.push_back(Readable(a));
  }
  for (const char* table : {"udp6", "tcp", "tcp6"}) {
    EXPECT_TRUE(LocalAddresses(pid, table).empty())
        << "pid " << pid << " has " << table << " sockets";
  }
  return readable;
}

// ---- Fixture -----------------------------------------------------------------------------

class DdsParticipant : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { SetIntraprocessDelivery(false); }

  static ParticipantOptions Options(const std::string& name) {
    ParticipantOptions o;
    o.domain_id = testing::TestDomainId();
    o.name = name;
    return o;
  }
  static std::unique_ptr<Participant> Make(const ParticipantOptions& o) {
    Result<std::unique_ptr<Participant>> p = Participant::Create(o);
    EXPECT_TRUE(p.ok()) << p.error;
    return std::move(p.value);
  }
  template <typename Msg>
  static std::unique_ptr<Writer<Msg>> WriterOf(Participant& p) {
    auto w = p.CreateWriter<Msg>();
    EXPECT_TRUE(w.ok()) << w.error;
    return std::move(w.value);
  }
  template <typename Msg>
  static std::unique_ptr<Reader<Msg>> ReaderOf(Participant& p) {
    auto r = p.CreateReader<Msg>();
    EXPECT_TRUE(r.ok()) << r.error;
    return std::move(r.value);
  }
  // Takes until `count` samples have arrived or timeout_s has passed.
  template <typename Msg>
  static std::vector<Sample<Msg>> TakeAtLeast(Reader<Msg>& r, std::size_t count, double timeout_s) {
    std::vector<Sample<Msg>> out;
    const Clock::time_point t0 = Clock::now();
    while (out.size() < count && SecondsSince(t0) < timeout_s) {
      r.WaitForData(0.1);
      for (Sample<Msg>& s : r.Take().samples) out.push_back(std::move(s));
    }
    return out;
  }
};

TEST_F(DdsParticipant, QosIsTheDocumentedOne) {
  const fdds::DataWriterQos raw = WriterQos(Topic::kRaw);
  EXPECT_EQ(raw.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(raw.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(raw.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(raw.history().depth, 10);
  EXPECT_EQ(raw.resource_limits().max_instances, 256);
  // Raw epochs: MANUAL_BY_TOPIC on both sides, asserted by the writer's own thread (qos.h).
  EXPECT_EQ(raw.liveliness().kind, fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS);
  EXPECT_EQ(ReaderQos(Topic::kRaw).liveliness().kind, fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS);
  EXPECT_EQ(raw.liveliness().lease_duration, ::eprosima::fastrtps::Duration_t(2.0));
  EXPECT_EQ(WriterQos(Topic::kNav).liveliness().kind, fdds::AUTOMATIC_LIVELINESS_QOS);
  const fdds::DataReaderQos nav = ReaderQos(Topic::kNav);
  EXPECT_EQ(nav.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(nav.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(nav.history().depth, 1);
  EXPECT_EQ(nav.liveliness().lease_duration, ::eprosima::fastrtps::Duration_t(2.0));
  EXPECT_EQ(ReaderQos(Topic::kStatus).durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  const fdds::DataWriterQos solution = WriterQos(Topic::kSolution);
  EXPECT_EQ(solution.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
  // Room reserved for every sample the history can hold (Fast DDS grows its per-reader lists
  // one entry at a time beyond), payloads allocated as used, no heartbeat after every sample.
  EXPECT_EQ(solution.resource_limits().max_instances, 256);
  EXPECT_EQ(solution.resource_limits().allocated_samples, 256 * 10);
  EXPECT_EQ(solution.endpoint().history_memory_policy,
            ::eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE);
  EXPECT_TRUE(solution.reliable_writer_qos().disable_heartbeat_piggyback);
  EXPECT_EQ(solution.publish_mode().kind, fdds::ASYNCHRONOUS_PUBLISH_MODE);
  // Solution readers ask for no liveliness (Fast DDS would renew the lease per sample); raw
  // readers keep theirs: the server notices a lost agent by it.
  EXPECT_EQ(ReaderQos(Topic::kSolution).liveliness().lease_duration,
            ::eprosima::fastrtps::c_TimeInfinite);
  EXPECT_EQ(ReaderQos(Topic::kRaw).liveliness().lease_duration,
            ::eprosima::fastrtps::Duration_t(2.0));
  EXPECT_EQ(solution.reliable_writer_qos().times.heartbeatPeriod,
            ::eprosima::fastrtps::Duration_t(0.05));
  EXPECT_EQ(raw.publish_mode().kind, fdds::SYNCHRONOUS_PUBLISH_MODE);
  EXPECT_FALSE(WriterQos(Topic::kRaw).reliable_writer_qos().disable_heartbeat_piggyback);
  EXPECT_EQ(ReaderQos(Topic::kSolution).resource_limits().allocated_samples, 10);
  EXPECT_FALSE(WriterQos(Topic::kNav).reliable_writer_qos().disable_heartbeat_piggyback);
  EXPECT_EQ(QosOptions{}.Validate(), "");
  QosOptions many;
  many.max_agents = kMaxAgentsLimit + 1;
  EXPECT_EQ(many.Validate(), "QosOptions::max_agents = 10001, must be in [1, 10000]");
  // Across hosts, explicitly: Fast DDS's builtin transports (every interface, multicast).
  ParticipantOptions lan;
  lan.transport = TransportMode::kAllInterfaces;
  EXPECT_TRUE(MakeParticipantQos(lan).transport().use_builtin_transports);
  EXPECT_TRUE(MakeParticipantQos(lan).transport().user_transports.empty());
  EXPECT_FALSE(MakeParticipantQos(ParticipantOptions{}).transport().use_builtin_transports);
}

TEST_F(DdsParticipant, OptionsAreValidated) {
  ParticipantOptions o;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(o.transport, TransportMode::kLoopback);  // on the host unless asked otherwise
  o.domain_id = 233;
  EXPECT_EQ(o.Validate(), "ParticipantOptions::domain_id = 233, must be in [0, 232]");
  EXPECT_EQ(Participant::Create(o).error,
            "ParticipantOptions::domain_id = 233, must be in [0, 232]");
  o = {};
  o.qos.liveliness_announcement_s = 3.0;
  EXPECT_EQ(o.Validate(),
            "ParticipantOptions::qos: QosOptions::liveliness_announcement_s = 3, must be in (0, "
            "liveliness_lease_s)");
  o = {};
  o.profile_file = "/nonexistent/profile.xml";
  EXPECT_EQ(Participant::Create(o).error,
            "/nonexistent/profile.xml: Fast DDS could not load it as an XML profiles file");
  o = Options("canyon-test-no-profile");
  o.profile_file = LoopbackProfilePath();
  o.profile_name = "no_such_profile";
  EXPECT_EQ(Participant::Create(o).error,
            "Fast DDS could not create a participant on domain " + std::to_string(o.domain_id) +
                " (profile 'no_such_profile' of " + LoopbackProfilePath() +
                "); its log on stderr says why");
  EXPECT_EQ(TransportModeFromString("all-interfaces"), TransportMode::kAllInterfaces);
  EXPECT_EQ(TransportModeFromString("loopback"), TransportMode::kLoopback);
  EXPECT_FALSE(TransportModeFromString("lan"));
}

// The shipped XML profile and MakeParticipantQos say the same thing.
TEST_F(DdsParticipant, XmlProfileMatchesTheQosBuiltInCode) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  ASSERT_TRUE(factory->load_XML_profiles_file(LoopbackProfilePath()) == kOk);
  fdds::DomainParticipantQos xml;
  ASSERT_TRUE(factory->get_participant_qos_from_profile("canyon_loopback", xml) == kOk);
  const fdds::DomainParticipantQos code = MakeParticipantQos(ParticipantOptions{});
  for (const fdds::DomainParticipantQos* q :
       {static_cast<const fdds::DomainParticipantQos*>(&xml), &code}) {
    SCOPED_TRACE(q == &xml ? "xml" : "code");
    EXPECT_FALSE(q->transport().use_builtin_transports);
    ASSERT_EQ(q->transport().user_transports.size(), 2u);
    const auto* shm = dynamic_cast<const ::eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(
        q->transport().user_transports[0].get());
    ASSERT_NE(shm, nullptr);
    EXPECT_EQ(shm->segment_size(), kShmSegmentBytes);
    EXPECT_EQ(shm->port_queue_capacity(), kShmPortQueueMessages);
    const auto* udp = dynamic_cast<const ::eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(
        q->transport().user_transports[1].get());
    ASSERT_NE(udp, nullptr);
    EXPECT_EQ(udp->interfaceWhiteList, std::vector<std::string>{"127.0.0.1"});
    EXPECT_EQ(udp->maxInitialPeersRange, 32u);
    const auto& builtin = q->wire_protocol().builtin;
    EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
    ASSERT_EQ(builtin.metatrafficUnicastLocatorList.size(), 1u);
    ASSERT_EQ(builtin.initialPeersList.size(), 1u);
    for (const auto* list : {&builtin.metatrafficUnicastLocatorList, &builtin.initialPeersList}) {
      const auto& loc = *list->begin();
      EXPECT_EQ(loc.kind, LOCATOR_KIND_UDPv4);
      EXPECT_EQ(::eprosima::fastrtps::rtps::IPLocator::toIPv4string(loc), "127.0.0.1");
      EXPECT_EQ(loc.port, 0u);
    }
    EXPECT_EQ(builtin.discovery_config.leaseDuration, ::eprosima::fastrtps::Duration_t(6.0));
    EXPECT_EQ(builtin.discovery_config.leaseDuration_announcementperiod,
              ::eprosima::fastrtps::Duration_t(1.0));
  }
}

// A reader made with an agent range gets only those agents' solutions: the writer's process
// filters (kAgentFilterClass is registered on both sides). Ranges are checked.
TEST_F(DdsParticipant, AFilteredSolutionReaderGetsOnlyItsAgents) {
  EXPECT_EQ((AgentRange{"RX2", ""}.Validate()), "");
  EXPECT_EQ((AgentRange{"RX2", "RX1"}.Validate()),
            "AgentRange: last 'RX1' sorts before first 'RX2'");
  EXPECT_NE((AgentRange{"../x", ""}.Validate().find("AgentRange::first")), std::string::npos);
  EXPECT_TRUE((AgentRange{"RX2", "RX4"}.Contains("RX3")));
  EXPECT_FALSE((AgentRange{"RX2", "RX4"}.Contains("RX5")));
  EXPECT_EQ((AgentRange{"RX2", "RX4"}.Expression()), "agent_id BETWEEN %0 AND %1");
  EXPECT_EQ((AgentRange{"RX2", ""}.Parameters()), std::vector<std::string>{"'RX2'"});

  auto server = Make(Options("canyon-test-server"));
  auto agents = Make(Options("canyon-test-agents"));
  ASSERT_TRUE(server && agents);
  auto writer = WriterOf<msg::Solution>(*server);
  auto one = agents->CreateSolutionReader({"RX2", ""});
  auto some = agents->CreateSolutionReader({"RX3", "RX4"});
  auto all = ReaderOf<msg::Solution>(*agents);
  ASSERT_TRUE(one.ok()) << one.error;
  ASSERT_TRUE(some.ok()) << some.error;
  EXPECT_FALSE(agents->CreateSolutionReader({"RX4", "RX3"}).ok());
  ASSERT_TRUE(writer->WaitForReaders(3, 5.0));
  methods::ReceiverFixes r;  // every method without a position
  for (const methods::Method m : methods::AllMethods()) r.fixes.emplace_back().method = m;
  for (const char* id : {"RX1", "RX2", "RX3", "RX4", "RX5"}) {
    r.id = id;
    for (int k = 0; k < 3; ++k) {  // three epochs
      r.rx_time = testing::TestEpochTime().PlusNs(k * gnss::kNsPerSecond);
      const Result<msg::Solution> m = ToSolutionMessage(r);
      ASSERT_TRUE(m.ok()) << m.error;
      EXPECT_EQ(writer->Write(m.value), "");
    }
  }
  const auto ids = [](const std::vector<Sample<msg::Solution>>& samples) {
    std::map<std::string, int> out;
    for (const Sample<msg::Solution>& s : samples) ++out[s.data.agent_id().to_string()];
    return out;
  };
  EXPECT_EQ(ids(TakeAtLeast(*all, 15, 5.0)),
            (std::map<std::string, int>{{"RX1", 3}, {"RX2", 3}, {"RX3", 3}, {"RX4", 3}, {"RX5", 3}}));
  // Whatever else would have come has had the time to.
  EXPECT_EQ(ids(TakeAtLeast(*one.value, 4, 1.0)), (std::map<std::string, int>{{"RX2", 3}}));
  EXPECT_EQ(ids(TakeAtLeast(*some.value, 7, 0.5)),
            (std::map<std::string, int>{{"RX3", 3}, {"RX4", 3}}));
}

// A raw epoch of 60 satellites and navigation data of 32 ephemerides arrive intact, between a
// participant configured in code and one made from the XML profile; a hostile epoch of 500
// satellites arrives too, and validation rejects it.
TEST_F(DdsParticipant, RawEpochsAndNavDataArriveIntact) {
  auto pub = Make(Options("canyon-test-pub"));
  ParticipantOptions from_xml = Options("canyon-test-sub");
  from_xml.profile_file = LoopbackProfilePath();
  auto sub = Make(from_xml);
  ASSERT_TRUE(pub && sub);
  auto raw_w = WriterOf<msg::RawEpoch>(*pub);
  auto nav_w = WriterOf<msg::NavData>(*pub);
  auto raw_r = ReaderOf<msg::RawEpoch>(*sub);
  auto nav_r = ReaderOf<msg::NavData>(*sub);
  ASSERT_TRUE(raw_w->WaitForReaders(1, 5.0));
  ASSERT_TRUE(nav_w->WaitForReaders(1, 5.0));

  const msg::RawEpoch epoch = testing::SyntheticRawEpoch("rover-60", 60);
  const msg::RawEpoch hostile = testing::SyntheticRawEpoch("rover-500", 500);
  const Result<msg::NavData> nav = ToNavMessage("nav-32", testing::SyntheticNav(32));
  ASSERT_TRUE(nav.ok());
  EXPECT_EQ(raw_w->Write(epoch), "");
  EXPECT_EQ(raw_w->Write(hostile), "");
  EXPECT_EQ(nav_w->Write(nav.value), "");

  const std::vector<Sample<msg::RawEpoch>> raws = TakeAtLeast(*raw_r, 2, 5.0);
  ASSERT_EQ(raws.size(), 2u);
  EXPECT_EQ(raws[0].data, epoch);  // every field of all 60 measurements
  EXPECT_EQ(raws[0].data.measurements().size(), 60u);
  EXPECT_GT(raws[0].reception_time_s, 0.0);
  EXPECT_GE(raws[0].reception_time_s + 1.0, raws[0].source_time_s);
  EXPECT_EQ(raws[1].data, hostile);
  RawEpochLimits limits;
  limits.reference_time = FromMessage(epoch.rx_time());
  EXPECT_EQ(ValidateRawEpoch(raws[0].data, limits), "");
  EXPECT_EQ(ValidateRawEpoch(raws[1].data, limits),
            "measurements: 500 entries, must be at most 255 (satellite-signal pairs)");

  const std::vector<Sample<msg::NavData>> navs = TakeAtLeast(*nav_r, 1, 5.0);
  ASSERT_EQ(navs.size(), 1u);
  EXPECT_EQ(navs[0].data, nav.value);
  EXPECT_EQ(NavDataFromMessage(navs[0].data).kepler, testing::SyntheticNav(32).kepler);
}

// Samples far larger than a UDP datagram (64 kB) or a shared-memory message go through whole:
// the largest raw epoch the IDL allows (1024 measurements, ~100 kB) and navigation data of
// 2048 Kepler sets (~600 kB), fragmented by Fast DDS.
TEST_F(DdsParticipant, SamplesLargerThanADatagramArriveWhole) {
  auto pub = Make(Options("canyon-test-big-pub"));
  auto sub = Make(Options("canyon-test-big-sub"));
  ASSERT_TRUE(pub && sub);
  auto raw_w = WriterOf<msg::RawEpoch>(*pub);
  auto nav_w = WriterOf<msg::NavData>(*pub);
  auto raw_r = ReaderOf<msg::RawEpoch>(*sub);
  auto nav_r = ReaderOf<msg::NavData>(*sub);
  ASSERT_TRUE(raw_w->WaitForReaders(1, 5.0));
  ASSERT_TRUE(nav_w->WaitForReaders(1, 5.0));
  const msg::RawEpoch epoch = testing::SyntheticRawEpoch("rover-1024", 1024);
  const Result<msg::NavData> nav = ToNavMessage("nav-2048", testing::SyntheticNav(2048));
  ASSERT_TRUE(nav.ok()) << nav.error;
  const Clock::time_point t0 = Clock::now();
  EXPECT_EQ(raw_w->Write(epoch), "");
  EXPECT_EQ(nav_w->Write(nav.value), "");
  const std::vector<Sample<msg::RawEpoch>> raws = TakeAtLeast(*raw_r, 1, 5.0);
  const std::vector<Sample<msg::NavData>> navs = TakeAtLeast(*nav_r, 1, 5.0);
  std::printf("1024-measurement epoch and 2048-ephemeris navigation data delivered in %.3f s\n",
              SecondsSince(t0));
  ASSERT_EQ(raws.size(), 1u);
  EXPECT_EQ(raws[0].data, epoch);
  ASSERT_EQ(navs.size(), 1u);
  EXPECT_EQ(navs[0].data, nav.value);
}

// Navigation data written before a reader exists reaches it when it joins (transient local),
// and only the last set of each source (keep last 1).
TEST_F(DdsParticipant, NavDataWrittenBeforeTheReaderJoinedStillArrives) {
  auto pub = Make(Options("canyon-test-nav-pub"));
  ASSERT_TRUE(pub);
  auto nav_w = WriterOf<msg::NavData>(*pub);
  const msg::NavData old_set = ToNavMessage("nav-late", testing::SyntheticNav(32)).value;
  const msg::NavData new_set = ToNavMessage("nav-late", testing::SyntheticNav(64)).value;
  ASSERT_EQ(nav_w->Write(old_set), "");
  ASSERT_EQ(nav_w->Write(new_set), "");
  EXPECT_EQ(nav_w->MatchedReaders(), 0);

  auto sub = Make(Options("canyon-test-nav-late"));
  ASSERT_TRUE(sub);
  auto nav_r = ReaderOf<msg::NavData>(*sub);
  const std::vector<Sample<msg::NavData>> navs = TakeAtLeast(*nav_r, 1, 5.0);
  ASSERT_EQ(navs.size(), 1u);
  EXPECT_EQ(navs[0].data, new_set);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(nav_r->Take().samples.empty());  // the old set is not kept
}

// An agent whose participant is deleted is reported lost, by its id.
TEST_F(DdsParticipant, LivelinessLostWhenTheWritersParticipantIsDeleted) {
  auto sub = Make(Options("canyon-test-server"));
  auto agent = Make(Options("canyon-test-agent"));
  ASSERT_TRUE(sub && agent);
  auto raw_r = ReaderOf<msg::RawEpoch>(*sub);
  auto raw_w = WriterOf<msg::RawEpoch>(*agent);
  ASSERT_TRUE(raw_w->WaitForReaders(1, 5.0));
  ASSERT_EQ(raw_w->Write(testing::SyntheticRawEpoch("rover-gone", 8)), "");
  ASSERT_EQ(TakeAtLeast(*raw_r, 1, 5.0).size(), 1u);
  // The writer's liveliness is told by Fast DDS's listener thread, which may come after the
  // sample itself.
  const Clock::time_point alive0 = Clock::now();
  while (raw_r->Liveliness().alive < 1 && SecondsSince(alive0) < 2.0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ(raw_r->Liveliness().alive, 1);

  const Clock::time_point t0 = Clock::now();
  raw_w.reset();
  agent.reset();
  std::vector<std::string> lost;
  while (lost.empty() && SecondsSince(t0) < 5.0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    lost = raw_r->Take().lost;
  }
  std::printf("deleted agent reported lost after %.3f s\n", SecondsSince(t0));
  EXPECT_EQ(lost, std::vector<std::string>{"rover-gone"});
  EXPECT_EQ(raw_r->Liveliness().alive, 0);
  EXPECT_GE(raw_r->Liveliness().lost_events, 1);
  EXPECT_TRUE(raw_r->Take().lost.empty());  // reported once
}

// An agent in another process that stops answering (SIGSTOP: a hung program or a cut link,
// without a goodbye) is reported lost within the liveliness lease, and the processes' sockets
// are all on 127.0.0.1.
TEST_F(DdsParticipant, AFrozenAgentInAnotherProcessIsReportedLost) {
  auto server = Make(Options("canyon-test-server"));
  ASSERT_TRUE(server);
  auto raw_r = ReaderOf<msg::RawEpoch>(*server);
  const pid_t child = StartChild(testing::TestDomainId(), "rover-child");
  ASSERT_GT(child, 0);
  const std::vector<Sample<msg::RawEpoch>> first = TakeAtLeast(*raw_r, 3, 8.0);
  ASSERT_GE(first.size(), 3u) << "no epochs from the child process";
  EXPECT_EQ(first[0].data.agent_id(), "rover-child");
  EXPECT_EQ(ValidateRawEpoch(first[0].data), "");

  // Both processes, with data flowing between them: UDP on 127.0.0.1 only.
  const std::vector<std::string> mine = ExpectLoopbackOnly(getpid());
  const std::vector<std::string> theirs = ExpectLoopbackOnly(child);
  EXPECT_GE(mine.size(), 2u);  // discovery and user unicast at least
  std::string listing;
  for (const std::string& s : mine) listing += " " + s;
  std::printf("this process's UDP sockets:%s\n", listing.c_str());
  listing.clear();
  for (const std::string& s : theirs) listing += " " + s;
  std::printf("the agent process's UDP sockets:%s\n", listing.c_str());

  ASSERT_EQ(kill(child, SIGSTOP), 0);
  const Clock::time_point t0 = Clock::now();
  std::vector<std::string> lost;
  while (lost.empty() && SecondsSince(t0) < 8.0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    lost = raw_r->Take().lost;
  }
  const double noticed_s = SecondsSince(t0);
  std::printf("frozen agent reported lost after %.3f s (liveliness lease %.1f s)\n",
              noticed_s,
              QosOptions{}.liveliness_lease_s);
  EXPECT_EQ(lost, std::vector<std::string>{"rover-child"});
  EXPECT_LT(noticed_s, QosOptions{}.liveliness_lease_s + 1.5);
  EXPECT_EQ(raw_r->Liveliness().not_alive, 1);

  // Awake again, it is alive again; then it ends cleanly.
  ASSERT_EQ(kill(child, SIGCONT), 0);
  EXPECT_GE(TakeAtLeast(*raw_r, 1, 5.0).size(), 1u);
  EXPECT_EQ(StopChild(child, 5.0), 0);
}

// An agent process killed (SIGKILL) while another one goes on publishing is reported lost
// within the liveliness lease. With AUTOMATIC liveliness Fast DDS 2.9 did not lapse the killed
// writer's while the reader kept hearing from another writer of the same kind (Fast DDS issue
// 4373, fixed from 2.10 on): the loss came with the participant's lease, after 5.93-6.02 s
// against 1.96 s for a killed agent alone; raw writers are MANUAL_BY_TOPIC now (qos.h).
TEST_F(DdsParticipant, AKilledAgentBesideALiveOneIsReportedLostWithinTheLease) {
  auto server = Make(Options("canyon-test-server"));
  ASSERT_TRUE(server);
  auto raw_r = ReaderOf<msg::RawEpoch>(*server);
  const pid_t killed = StartChild(testing::TestDomainId(), "rover-killed");
  const pid_t alive = StartChild(testing::TestDomainId(), "rover-alive");
  ASSERT_GT(killed, 0);
  ASSERT_GT(alive, 0);
  std::set<std::string> heard;
  const Clock::time_point h0 = Clock::now();
  while (heard.size() < 2 && SecondsSince(h0) < 8.0) {
    for (const Sample<msg::RawEpoch>& s : TakeAtLeast(*raw_r, 1, 0.5)) {
      heard.insert(s.data.agent_id().to_string());
    }
  }
  ASSERT_EQ(heard.size(), 2u) << "no epochs from both child processes";

  ASSERT_EQ(kill(killed, SIGKILL), 0);
  const Clock::time_point t0 = Clock::now();
  std::vector<std::string> lost;
  const double bound_s = ParticipantOptions{}.lease_duration_s + 1.5;  // to see the time
  while (lost.empty() && SecondsSince(t0) < bound_s) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    lost = raw_r->Take().lost;
  }
  const double noticed_s = SecondsSince(t0);
  std::printf("killed agent beside a live one reported lost after %.3f s (liveliness lease "
              "%.1f s, participant lease %.1f s)\n",
              noticed_s,
              QosOptions{}.liveliness_lease_s,
              ParticipantOptions{}.lease_duration_s);
  EXPECT_EQ(lost, std::vector<std::string>{"rover-killed"});
  EXPECT_LT(noticed_s, QosOptions{}.liveliness_lease_s + 1.5);
  int status = 0;
  EXPECT_EQ(waitpid(killed, &status, 0), killed);
  // The other one is still heard from, and ends cleanly.
  EXPECT_GE(TakeAtLeast(*raw_r, 1, 2.0).size(), 1u);
  EXPECT_EQ(StopChild(alive, 5.0), 0);
}

}  // namespace
}  // namespace canyon::dds
