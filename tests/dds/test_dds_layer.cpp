// The DDS layer over real Fast DDS in one process: profiles from the XML, typed round trips,
// matched counters, and clear start-up errors.

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "pkm/dds/endpoint.hpp"
#include "pkm/dds/participant.hpp"
#include "pkm/dds/wakeup.hpp"
#include "test_domain.hpp"

namespace pkm::dds {
namespace {

using namespace std::chrono_literals;

using test::testDomain;  // a domain of its own per test process (test_domain.hpp)

ParticipantOptions options() {
  ParticipantOptions o;
  o.profiles_file = PKM_PROFILES;
  o.domain = testDomain();
  o.name = "test_dds";
  return o;
}

template <class T>
bool receive(Reader<T>& reader, T& out) {
  for (int i = 0; i < 200; ++i) {  // up to 2 s for discovery and delivery
    if (reader.wait(10ms) && reader.take(out)) return true;
  }
  return false;
}

TEST(DdsLayer, JointStateRoundTripOnTheLockstepProfile) {
  Participant p(options());
  Reader<msg::JointState> reader(p, kJointStateTopic, "joint_state_lockstep_reader");
  Writer<msg::JointState> writer(p, kJointStateTopic, "joint_state_lockstep_writer");
  ASSERT_TRUE(writer.waitForReaders(1, 2000ms));
  msg::JointState js;
  js.stamp().cycle(42);
  js.stamp().time_ns(123456789);
  js.joint({0, 1, 2});
  js.position({0.1, -0.2, 0.3});
  js.drive_state({msg::DRIVE_ENABLED, msg::DRIVE_ENABLED, msg::DRIVE_FAULT});
  ASSERT_TRUE(writer.write(js));
  msg::JointState got;
  ASSERT_TRUE(receive(reader, got));
  EXPECT_EQ(got.stamp().cycle(), 42u);
  EXPECT_EQ(got.stamp().time_ns(), 123456789);
  EXPECT_EQ(got.position(), js.position());
  EXPECT_EQ(got.drive_state()[2], msg::DRIVE_FAULT);
  EXPECT_EQ(writer.status().samples.load(), 1u);
  EXPECT_EQ(reader.status().samples.load(), 1u);
  EXPECT_EQ(reader.status().matched.load(), 1);
}

// The event-driven cycle's wake-up: a post before the wait is not lost (the owner reads the
// epoch before it drains, so a sample that lands after the drain returns the wait at once),
// and without a post the wait runs to its timeout.
TEST(Wakeup, APostBeforeTheWaitIsNotLostAndNoPostTimesOut) {
  Wakeup w;
  const std::uint32_t seen = w.epoch();
  w.notify();
  EXPECT_TRUE(w.waitFor(seen, 0ns));
  EXPECT_TRUE(w.waitFor(seen, 10s));  // returns at once: the epoch moved
  const std::uint32_t now = w.epoch();
  EXPECT_EQ(now, seen + 1);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(w.waitFor(now, 20ms));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 20ms);
}

// Two threads hand a token back and forth through two wake-ups, each posting while the other
// may be anywhere between reading the epoch and sleeping: a lost wake-up would end a round on
// its 5 s timeout.
TEST(Wakeup, PingPongBetweenTwoThreadsLosesNoWakeUp) {
  constexpr int kRounds = 5000;
  Wakeup ping, pong;
  int answered = 0;
  std::thread peer([&] {
    std::uint32_t seen = 0;
    for (int i = 0; i < kRounds; ++i) {
      if (!ping.waitFor(seen, 5s)) return;
      seen = ping.epoch();
      ++answered;  // read by the main thread after the join
      pong.notify();
    }
  });
  int rounds = 0;
  for (int i = 0; i < kRounds; ++i) {
    const std::uint32_t seen = pong.epoch();
    ping.notify();
    if (!pong.waitFor(seen, 5s)) break;
    ++rounds;
  }
  peer.join();
  EXPECT_EQ(rounds, kRounds);
  EXPECT_EQ(answered, kRounds);
}

// A reader made with a wake-up posts it when samples arrive (its data callback does nothing
// else: the samples wait for the owner's take); one without is not announced.
TEST(DdsLayer, AReaderWithAWakeupPostsItWhenSamplesArrive) {
  Participant p(options());
  Wakeup wake;
  EndpointCallbacks cb;
  cb.wakeup = &wake;
  Reader<msg::JointState> reader(p, kJointStateTopic, "joint_state_lockstep_reader", cb);
  Writer<msg::JointState> writer(p, kJointStateTopic, "joint_state_lockstep_writer");
  ASSERT_TRUE(writer.waitForReaders(1, 2000ms));
  msg::JointState js;
  std::uint32_t seen = wake.epoch();
  for (std::uint64_t k = 1; k <= 3; ++k) {
    js.stamp().cycle(k);
    ASSERT_TRUE(writer.write(js));
  }
  // The owner takes only after the posts: the callback returned without anyone taking.
  std::uint64_t last = 0;
  int taken = 0;
  for (int i = 0; i < 50 && taken < 3; ++i) {
    ASSERT_TRUE(wake.waitFor(seen, 2s)) << "no wake-up for a sample";
    seen = wake.epoch();
    msg::JointState got;
    while (reader.take(got)) {
      EXPECT_GT(got.stamp().cycle(), last);
      last = got.stamp().cycle();
      ++taken;
    }
  }
  EXPECT_EQ(taken, 3);
  EXPECT_GE(wake.epoch(), 1u);
  // No sample, no post.
  EXPECT_FALSE(wake.waitFor(wake.epoch(), 50ms));
}

// The participant profile comes from the options, else $PKM_DDS_PARTICIPANT, else
// pkm_participant.
TEST(DdsLayer, ParticipantProfileFromTheEnvironment) {
  EXPECT_EQ(defaultParticipantProfile(), "pkm_participant");
  setenv("PKM_DDS_PARTICIPANT", "nope", 1);
  EXPECT_EQ(defaultParticipantProfile(), "nope");
  try {
    Participant bad(options());
    ADD_FAILURE() << "an unknown profile from the environment was accepted";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("no participant profile 'nope'"), std::string::npos);
  }
  ParticipantOptions o = options();
  o.participant_profile = "pkm_participant";  // the option wins over the environment
  EXPECT_NO_THROW(Participant{o});
  unsetenv("PKM_DDS_PARTICIPANT");
  EXPECT_NO_THROW(Participant{options()});
}

// The supervisor watches its peers through the liveliness of their cyclic writers, on the
// real-time and the (best-effort) lock-step profiles alike: a writer that writes nothing is
// still alive (AUTOMATIC), on every one of them.
TEST(DdsLayer, LivelinessIsReportedOnEveryCyclicProfile) {
  for (const char* topic : {"joint_state", "ee_state", "drive_command"}) {
    for (const char* mode : {"", "_lockstep"}) {
      const std::string w = std::string(topic) + mode + "_writer";
      const std::string r = std::string(topic) + mode + "_reader";
      ParticipantOptions wo = options(), ro = options();
      wo.name = "test_dds_writer";
      ro.name = "test_dds_reader";
      Participant pr(ro);
      Reader<msg::JointState> reader(pr, std::string("pkm/test_liveliness_") + topic + mode, r);
      {
        Participant pw(wo);
        Writer<msg::JointState> writer(pw, std::string("pkm/test_liveliness_") + topic + mode, w);
        ASSERT_TRUE(writer.waitForReaders(1, 5000ms)) << w;
        bool alive = false;
        for (int i = 0; i < 500 && !alive; ++i) {  // up to 5 s
          reader.wait(10ms);
          alive = reader.status().alive_peers.load() == 1;
        }
        EXPECT_TRUE(alive) << r << ": no liveliness from a silent " << w;
      }
    }
  }
}

// The peer watch's rule (writersAlive): alive while liveliness says so or while samples keep
// coming within the silence window.
TEST(DdsLayer, WritersAliveByLivelinessOrBySamplesWithinTheWindow) {
  const long long ms = 1'000'000, now = 10'000 * ms, silence = 300 * ms;
  EndpointStatus s;
  EXPECT_FALSE(writersAlive(s, now, silence)) << "nothing heard yet";
  s.alive_peers = 1;
  EXPECT_FALSE(writersAlive(s, now, silence)) << "liveliness says alive, but nothing matched";
  s.matched = 1;
  EXPECT_TRUE(writersAlive(s, now, silence)) << "liveliness says alive, no sample yet";
  s.alive_peers = 0;
  s.last_sample_ns = now - 100 * ms;
  EXPECT_TRUE(writersAlive(s, now, silence)) << "samples coming, liveliness says not alive";
  s.last_sample_ns = now - 300 * ms;
  EXPECT_FALSE(writersAlive(s, now, silence)) << "silent for the whole window";
  s.alive_peers = -1;  // Fast DDS's count can go below zero around a restart
  s.last_sample_ns = now - 1 * ms;
  EXPECT_TRUE(writersAlive(s, now, silence));
  s.last_sample_ns = now - 1000 * ms;
  EXPECT_FALSE(writersAlive(s, now, silence));
  // A killed writer unmatched (participant lease) without its liveliness lost reported.
  s.alive_peers = 1;
  s.matched = 0;
  EXPECT_FALSE(writersAlive(s, now, silence)) << "alive_count left at 1 by an unmatched writer";
  s.last_sample_ns = now - 1 * ms;
  EXPECT_TRUE(writersAlive(s, now, silence)) << "samples still prove it alive";
}

// A peer with a heartbeat (heartbeatAlive): its silence beyond the heartbeat bound loses it
// even while Fast DDS still reports it alive and matched (a kill -9'd supervisor stayed so
// for the gateway for more than 30 s in one CI run).
TEST(DdsLayer, AHeartbeatPeerSilentBeyondItsBoundIsLostWhateverLivelinessSays) {
  const long long ms = 1'000'000, now = 10'000 * ms, silence = 300 * ms, beat = 500 * ms;
  EndpointStatus s;
  EXPECT_FALSE(heartbeatAlive(s, now, silence, beat)) << "nothing heard yet";
  s.alive_peers = 1;
  s.matched = 1;
  EXPECT_TRUE(heartbeatAlive(s, now, silence, beat)) << "alive and matched, no sample yet";
  s.last_sample_ns = now - 499 * ms;
  EXPECT_TRUE(heartbeatAlive(s, now, silence, beat)) << "alive, last heartbeat within bound";
  s.last_sample_ns = now - 500 * ms;
  EXPECT_FALSE(heartbeatAlive(s, now, silence, beat)) << "alive and matched, but silent";
  EXPECT_TRUE(writersAlive(s, now, silence)) << "what liveliness alone would have said";
  s.alive_peers = 0;
  s.last_sample_ns = now - 100 * ms;
  EXPECT_TRUE(heartbeatAlive(s, now, silence, beat)) << "heartbeats coming, liveliness not";
  s.last_sample_ns = now - 400 * ms;
  EXPECT_FALSE(heartbeatAlive(s, now, silence, beat)) << "the writersAlive window still holds";
}

// Over real DDS: taken samples are stamped on the steady clock, and a writer whose process
// goes is lost once its liveliness has lapsed and the window since its last sample has passed.
TEST(DdsLayer, AWriterThatGoesIsLostOnceItsLivelinessAndTheWindowHaveLapsed) {
  ParticipantOptions wo = options(), ro = options();
  wo.name = "test_dds_writer";
  ro.name = "test_dds_reader";
  Participant pr(ro);
  Reader<msg::SupervisorState> reader(pr, kSupervisorStateTopic, "supervisor_state_reader");
  const long long window = 200'000'000;  // 0.2 s
  {
    Participant pw(wo);
    Writer<msg::SupervisorState> writer(pw, kSupervisorStateTopic, "supervisor_state_writer");
    ASSERT_TRUE(writer.waitForReaders(1, 5000ms));
    msg::SupervisorState st;
    st.mode(msg::MODE_READY);
    ASSERT_TRUE(writer.write(st));
    msg::SupervisorState got;
    const long long before = steadyNowNs();
    ASSERT_TRUE(receive(reader, got));
    EXPECT_GE(reader.status().last_sample_ns.load(), before);
    EXPECT_LE(reader.status().last_sample_ns.load(), steadyNowNs());
    EXPECT_TRUE(writersAlive(reader.status(), window));
  }
  bool lost = false;
  for (int i = 0; i < 500 && !lost; ++i) {  // up to 5 s (liveliness lease 0.1 s)
    reader.wait(10ms);
    lost = !writersAlive(reader.status(), window);
  }
  ASSERT_TRUE(lost) << "a writer gone for 5 s still counts as alive";
  EXPECT_LE(reader.status().alive_peers.load(), 0);
  EXPECT_GE(steadyNowNs() - reader.status().last_sample_ns.load(), window);
}

TEST(DdsLayer, TransientLocalStateReachesLateReader) {
  Participant p(options());
  Writer<msg::SupervisorState> writer(p, kSupervisorStateTopic, "supervisor_state_writer");
  msg::SupervisorState s;
  s.mode(msg::MODE_HOLD);
  s.reason("late joiner");
  ASSERT_TRUE(writer.write(s));
  Reader<msg::SupervisorState> reader(p, kSupervisorStateTopic, "supervisor_state_reader");
  msg::SupervisorState got;
  ASSERT_TRUE(receive(reader, got));
  EXPECT_EQ(got.mode(), msg::MODE_HOLD);
  EXPECT_EQ(got.reason(), "late joiner");
}

TEST(Ros2Names, TopicAndTypeNamesAsRos2MiddlewaresPutThemOnTheWire) {
  EXPECT_EQ(ros2TopicName(kEeStateTopic), "rt/pkm/ee_state");
  EXPECT_EQ(ros2TypeName("pkm::msg::EndEffectorState"), "pkm::msg::dds_::EndEffectorState_");
  EXPECT_EQ(ros2TypeName("pkm::msg::CycleStamp"), "pkm::msg::dds_::CycleStamp_");
}

TEST(Ros2Names, FromTheOptionElseTheEnvironment) {
  unsetenv("PKM_ROS2_NAMES");
  EXPECT_FALSE(ros2NamesFrom(false));
  EXPECT_TRUE(ros2NamesFrom(true));
  setenv("PKM_ROS2_NAMES", "1", 1);
  EXPECT_TRUE(ros2NamesFrom(false));
  setenv("PKM_ROS2_NAMES", "0", 1);
  EXPECT_FALSE(ros2NamesFrom(false));
  setenv("PKM_ROS2_NAMES", "yes", 1);
  try {
    ros2NamesFrom(false);
    ADD_FAILURE() << "PKM_ROS2_NAMES=yes accepted";
  } catch (const DdsError& e) {
    EXPECT_STREQ(e.what(), "PKM_ROS2_NAMES='yes' is not 0 or 1");
  }
  unsetenv("PKM_ROS2_NAMES");
}

// Two participants under ROS 2 names talk; one under pkm's names hears neither.
TEST(Ros2Names, OnlyParticipantsOfTheSameNamingMatch) {
  ParticipantOptions ros2 = options();
  ros2.ros2_names = true;
  Participant a(ros2);
  Participant b(ros2);
  Participant plain(options());
  EXPECT_TRUE(a.ros2Names());
  EXPECT_FALSE(plain.ros2Names());
  EXPECT_EQ(a.wireTopicName(kSupervisorStateTopic), "rt/pkm/supervisor_state");
  Writer<msg::SupervisorState> writer(a, kSupervisorStateTopic, "supervisor_state_writer");
  Reader<msg::SupervisorState> reader(b, kSupervisorStateTopic, "supervisor_state_reader");
  Reader<msg::SupervisorState> other(plain, kSupervisorStateTopic, "supervisor_state_reader");
  ASSERT_TRUE(writer.waitForReaders(1, 10s));
  msg::SupervisorState s;
  s.reason("ros 2");
  ASSERT_TRUE(writer.write(s));
  msg::SupervisorState got;
  ASSERT_TRUE(receive(reader, got));
  EXPECT_EQ(got.reason(), "ros 2");
  EXPECT_EQ(writer.status().matched.load(), 1) << "the plain-named reader matched";
  EXPECT_EQ(other.status().matched.load(), 0);
  EXPECT_FALSE(other.take(got));
}

TEST(DdsLayer, MissingProfileIsAClearError) {
  Participant p(options());
  try {
    Writer<msg::DriveCommand> w(p, kDriveCommandTopic, "no_such_profile");
    FAIL();
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("no data_writer profile 'no_such_profile'"),
              std::string::npos);
    EXPECT_NE(std::string(e.what()).find("pkm-profiles.xml"), std::string::npos);
  }
}

TEST(DdsLayer, XmlThatDoesNotLoadIsAClearError) {
  const std::string path = "/tmp/pkm-bad-profiles-" + std::to_string(getpid()) + ".xml";
  std::ofstream(path) << "<dds><profiles><participant profile_name=\"x\"><bogus/></participant>"
                         "</profiles></dds>";
  ParticipantOptions o = options();
  o.profiles_file = path;
  try {
    Participant p(o);
    FAIL();
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("do not load"), std::string::npos);
  }
  std::remove(path.c_str());
  o.profiles_file = "/nonexistent/profiles.xml";
  EXPECT_THROW(Participant{o}, DdsError);
}

TEST(DdsLayer, MissingParticipantProfileIsAClearError) {
  ParticipantOptions o = options();
  o.participant_profile = "nope";
  try {
    Participant p(o);
    FAIL();
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("no participant profile 'nope'"), std::string::npos);
  }
}

// The Discovery Server list: Fast DDS's ROS_DISCOVERY_SERVER format (id = position).
TEST(DiscoveryServers, ParsesIdsPortsAndEmptyPositions) {
  auto l = parseDiscoveryServers("169.254.1.2:11811", "x");
  ASSERT_EQ(l.size(), 1u);
  EXPECT_EQ(l[0].id, 0);
  EXPECT_EQ(l[0].ip, "169.254.1.2");
  EXPECT_EQ(l[0].port, 11811);
  l = parseDiscoveryServers(";127.0.0.1:7400;169.254.0.9", "x");
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[0].id, 1);
  EXPECT_EQ(l[0].port, 7400);
  EXPECT_EQ(l[1].id, 2);
  EXPECT_EQ(l[1].ip, "169.254.0.9");
  EXPECT_EQ(l[1].port, 11811);  // the default port
}

TEST(DiscoveryServers, AMalformedListNamesTheOptionAndTheReason) {
  auto error = [](const std::string& text) -> std::string {
    try {
      parseDiscoveryServers(text, "--discovery-server");
    } catch (const DdsError& e) {
      return e.what();
    }
    return "";
  };
  for (const char* bad : {"", ";", "host.example:11811", "1.2.3:11811", "1.2.3.4:0",
                          "1.2.3.4:65536", "1.2.3.4:", "1.2.3.4:80x", "1.2.3.4:11811;x"}) {
    const std::string e = error(bad);
    EXPECT_NE(e.find("--discovery-server"), std::string::npos) << bad;
    EXPECT_NE(e.find("is not a discovery server list"), std::string::npos) << bad;
    EXPECT_EQ(e.find('\n'), std::string::npos) << bad;
  }
  EXPECT_NE(error("1.2.3.4:99999").find("'99999' is not a UDP port"), std::string::npos);
}

// Unicast initial peers (PKM_DDS_PEERS): IPv4 addresses, ';'-separated, empty entries skipped.
TEST(DiscoveryPeers, ParsesAddressesAndNamesTheVariableOnBadInput) {
  EXPECT_EQ(parsePeers("169.254.77.1;169.254.77.2", "x"),
            (std::vector<std::string>{"169.254.77.1", "169.254.77.2"}));
  EXPECT_EQ(parsePeers(";127.0.0.1;", "x"), (std::vector<std::string>{"127.0.0.1"}));
  for (const char* bad : {"", ";", "host.example", "1.2.3", "1.2.3.4:7400", "1.2.3.4;x"}) {
    try {
      parsePeers(bad, "PKM_DDS_PEERS");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const DdsError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("PKM_DDS_PEERS: '"), std::string::npos) << m;
      EXPECT_NE(m.find("is not a peer list IP[;IP]"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  // A participant refuses a malformed variable before anything is created.
  setenv("PKM_DDS_PEERS", "169.254.77.1;nope", 1);
  try {
    Participant p(options());
    ADD_FAILURE() << "a participant took PKM_DDS_PEERS=169.254.77.1;nope";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("'nope' is not an IPv4 address"), std::string::npos)
        << e.what();
  }
  unsetenv("PKM_DDS_PEERS");
}

// No server answers on this loopback port: the participant is created (no hang), and says
// which server has not answered. The variable is the default, the option wins over it.
TEST(DiscoveryServers, AnUnreachableServerIsReportedNotWaitedFor) {
  setenv("PKM_DISCOVERY_SERVER", "127.0.0.1:9", 1);
  ParticipantOptions o = options();
  {
    Participant p(o);
    ASSERT_EQ(p.discoveryServers().size(), 1u);
    EXPECT_EQ(p.discoveryServers()[0], "server 0 at 127.0.0.1:9");
    std::this_thread::sleep_for(200ms);  // not a synchronisation: nobody will answer
    ASSERT_EQ(p.unansweredDiscoveryServers().size(), 1u);
  }
  o.discovery_servers = ";127.0.0.1:11";
  o.discovery_role = DiscoveryRole::kSuperClient;
  {
    Participant p(o);
    ASSERT_EQ(p.discoveryServers().size(), 1u);
    EXPECT_EQ(p.discoveryServers()[0], "server 1 at 127.0.0.1:11");
  }
  setenv("PKM_DISCOVERY_SERVER", "nonsense", 1);
  try {
    Participant p(options());
    FAIL();
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("PKM_DISCOVERY_SERVER"), std::string::npos);
  }
  unsetenv("PKM_DISCOVERY_SERVER");
  EXPECT_TRUE(Participant(options()).discoveryServers().empty());
}

}  // namespace
}  // namespace pkm::dds
