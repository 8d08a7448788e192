// pkm topics / pkm echo: the stack's topics, what is live on the domain, and their samples.

#include <csignal>
#include <cstdio>
#include <iostream>

#include "cli_common.hpp"
#include "dds_cli_options.hpp"
#include "dds_message_json.hpp"
#include "dds_topic_table.hpp"
#include "pkm/dds/discovery.hpp"
#include "pkm/dds/endpoint.hpp"
#include "stack_client_names.hpp"

namespace pkm::cli {

void declareTopics(CLI::App& c) {
  cmdline::setProse(
      c,
      "The nine pkm topics with their IDL types, writers and readers, nominal rates and the QoS\n"
      "profiles (deploy/dds/pkm-profiles.xml) their endpoints use (*_lockstep_* for the cyclic\n"
      "topics under --lockstep). With --ros2-names, the names as the stack started so uses "
      "them.\n");
  cmdline::flag(c, "live",
                "instead, listen on the domain for --duration seconds and list the participants "
                "and the writers / readers they announce");
  cmdline::value(c, "duration", "S", "with --live: how long to listen")->default_str("1");
  declareJson(c, "machine-readable output");
  declareDdsOptions(c);
}

void declareEcho(CLI::App& c) {
  cmdline::setProse(
      c,
      "Subscribes to a pkm topic (joint_state or pkm/joint_state; see pkm topics) and prints\n"
      "every sample decoded, field by field, until Ctrl-C or --count samples. State topics\n"
      "(drive_status, trajectory, supervisor_state) are read with their own reliable,\n"
      "transient-local reader profile, so the current value prints at once; the others with\n"
      "the best-effort 'monitor_reader' profile, which matches both real-time and lock-step\n"
      "writers. TOPIC is the pkm name with --ros2-names too (ee_state, pkm/ee_state).\n");
  cmdline::positional(c, "topic", "TOPIC", "the topic (see pkm topics)");
  cmdline::value(c, "count", "N", "stop after N samples");
  cmdline::value(c, "timeout", "S", "fail (exit 1) if no sample has arrived after S seconds")
      ->default_str("wait");
  declareJson(c, "one JSON object per line and sample");
  declareDdsOptions(c);
}

namespace {

std::atomic<bool> g_stop{false};
extern "C" void onStopSignal(int) {
  g_stop = true;
}

}  // namespace

int runTopics(const Args& args) {
  const bool json = args.has("json");
  if (!args.has("live")) {
    if (args.has("duration")) throw UsageError("--duration needs --live");
    const bool ros2 = ddsRos2Names(args);
    const auto name = [&](const TopicInfo& t) {
      return ros2 ? dds::ros2TopicName(t.name) : std::string(t.name);
    };
    const auto type = [&](const TopicInfo& t) {
      return ros2 ? dds::ros2TypeName(t.type) : std::string(t.type);
    };
    if (json) {
      Json out = Json::array();
      for (const auto& t : topicTable()) {
        Json profiles = {{"writer", t.profile("writer", false)},
                         {"reader", t.profile("reader", false)}};
        if (t.cyclic) {
          profiles["writer_lockstep"] = t.profile("writer", true);
          profiles["reader_lockstep"] = t.profile("reader", true);
        }
        out.push_back({{"name", name(t)},
                       {"type", type(t)},
                       {"from", t.from},
                       {"to", t.to},
                       {"rate", t.rate},
                       {"cyclic", t.cyclic},
                       {"profiles", profiles}});
      }
      std::cout << out.dump(2) << "\n";
      return 0;
    }
    for (const auto& t : topicTable()) {
      std::printf("%-22s %-28s %s -> %s, %s\n", name(t).c_str(), type(t).c_str(), t.from, t.to,
                  t.rate);
      std::printf("%-22s profiles %s / %s", "", t.profile("writer", false).c_str(),
                  t.profile("reader", false).c_str());
      if (t.cyclic) {
        std::printf(" (lock-step: %s / %s)", t.profile("writer", true).c_str(),
                    t.profile("reader", true).c_str());
      }
      std::printf("\n");
    }
    return 0;
  }
  const auto duration = secondsOption(args, "duration", 1.0);
  const dds::DiscoverySnapshot snap =
      dds::discover(participantOptions(args, "pkm-topics-live"), duration);
  if (json) {
    Json parts = Json::array();
    for (const auto& p : snap.participants) {
      parts.push_back({{"name", p.name}, {"guid_prefix", p.guid_prefix}});
    }
    Json eps = Json::array();
    for (const auto& e : snap.endpoints) {
      eps.push_back({{"topic", e.topic},
                     {"kind", e.kind},
                     {"type", e.type},
                     {"participant", e.participant},
                     {"reliability", e.reliability},
                     {"durability", e.durability}});
    }
    std::cout
        << Json{{"domain", ddsDomain(args)}, {"participants", parts}, {"endpoints", eps}}.dump(2)
        << "\n";
    return 0;
  }
  std::printf("domain %d: %zu participant(s), %zu endpoint(s) after %.1f s\n", ddsDomain(args),
              snap.participants.size(), snap.endpoints.size(),
              static_cast<double>(duration.count()) / 1000.0);
  for (const auto& p : snap.participants) {
    std::printf("  participant %-24s %s\n", p.name.empty() ? "(unnamed)" : p.name.c_str(),
                p.guid_prefix.c_str());
  }
  for (const auto& e : snap.endpoints) {
    std::printf("  %-24s %-6s %-28s %-20s %s, %s\n", e.topic.c_str(), e.kind.c_str(),
                e.type.c_str(), e.participant.c_str(), e.reliability.c_str(), e.durability.c_str());
  }
  return 0;
}

int runEcho(const Args& args) {
  if (!args.has("topic")) throw UsageError("give exactly one TOPIC (see pkm topics)");
  const TopicInfo& topic = findTopic(args.get("topic"));
  long long count = 0;
  if (args.has("count")) {
    const double c = args.number("count");
    if (c < 1 || c != static_cast<double>(static_cast<long long>(c))) {
      throw UsageError("--count must be a positive integer");
    }
    count = static_cast<long long>(c);
  }
  const bool has_timeout = args.has("timeout");
  const auto timeout = secondsOption(args, "timeout", 1.0);
  const bool json = args.has("json");

  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  dds::Participant participant(participantOptions(args, "pkm-echo"));
  return visitTopicType(topic, [&](auto tag) {
    using T = typename decltype(tag)::type;
    dds::Reader<T> reader(participant, topic.name, topic.monitorProfile());
    const auto start = std::chrono::steady_clock::now();
    long long printed = 0;
    T sample;
    while (!g_stop && (count == 0 || printed < count)) {
      if (!reader.wait(std::chrono::milliseconds(100))) {
        if (has_timeout && printed == 0 && std::chrono::steady_clock::now() - start > timeout) {
          throw std::runtime_error("no sample on " + std::string(topic.name) + " (domain " +
                                   std::to_string(participant.domain()) + ") within " +
                                   args.get("timeout") + " s");
        }
        continue;
      }
      while ((count == 0 || printed < count) && reader.take(sample)) {
        const Json j = toJson(sample);
        if (json) {
          std::cout << j.dump() << "\n";
        } else {
          std::cout << (printed == 0 ? "" : "---\n") << toText(j);
        }
        std::cout.flush();
        ++printed;
      }
    }
    return 0;
  });
}

}  // namespace pkm::cli
