// pkm replay: republishes a pkm recording (MCAP) with its recorded timing.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <thread>

#include "cli_common.hpp"
#include "dds_cli_options.hpp"
#include "dds_message_json.hpp"
#include "dds_topic_table.hpp"
#include "mcap_recording.hpp"
#include "pkm/dds/raw_endpoint.hpp"
#include "stack_client_names.hpp"

namespace pkm::cli {

void declareReplay(CLI::App& c) {
  cmdline::setProse(
      c,
      "Republishes the samples of a pkm record file on their topics, byte for byte, spaced as\n"
      "they were received (log_time), R times as fast, with the topics' own writer profiles\n"
      "(*_lockstep_writer for the cyclic topics with --lockstep). The whole file is checked first\n"
      "(MCAP structure, CRCs, indexes, every channel a pkm topic with its omgidl schema, every\n"
      "sample a valid CDR sample of its type): a truncated, corrupt or foreign file is one line\n"
      "and exit 1, and nothing is published. Do not replay onto a domain where a stack runs:\n"
      "its services would take the recorded drive commands, operator commands and trajectories.\n"
      "A recording made with or without ROS 2 names replays under either.\n");
  cmdline::positional(c, "recording", "RUN.mcap", "the pkm record file");
  cmdline::value(c, "rate", "R", "speed factor (2: twice as fast)")->default_str("1");
  cmdline::value(c, "topics", "LIST", "only these topics")->default_str("every topic in the file");
  cmdline::value(c, "wait-readers", "S",
                 "before the first sample, wait up to S seconds until every replayed topic has a "
                 "matched reader")
      ->default_str("1");
  cmdline::flag(c, "lockstep", "the cyclic topics' lock-step writer profiles");
  declareDdsOptions(c);
}

namespace {

std::atomic<bool> g_stop{false};
extern "C" void onReplayStopSignal(int) {
  g_stop = true;
}

}  // namespace

int runReplay(const Args& args) {
  if (!args.has("recording")) throw UsageError("give exactly one recording (RUN.mcap)");
  const std::string file = args.get("recording");
  const double rate = args.number("rate", 1.0);
  if (!(rate > 0.0)) throw UsageError("--rate must be positive");
  const auto wait_readers = secondsOption(args, "wait-readers", 1.0);
  std::vector<const TopicInfo*> wanted;
  if (args.has("topics")) {
    for (const auto& name : args.list("topics")) wanted.push_back(&findTopic(name));
  }
  const bool lockstep = args.has("lockstep");

  // Everything is validated before any DDS entity exists.
  const Recording rec = readRecording(file);
  std::vector<const mcap::Message*> order;
  for (const auto& m : rec.file.messages) {
    const TopicInfo* t = rec.topicOf(m.channel_id);
    if (wanted.empty() || std::find(wanted.begin(), wanted.end(), t) != wanted.end())
      order.push_back(&m);
  }
  if (order.empty()) {
    throw std::runtime_error(file + ": no samples" +
                             (wanted.empty() ? std::string() : " of the chosen topics"));
  }
  std::stable_sort(order.begin(), order.end(), [](const mcap::Message* a, const mcap::Message* b) {
    return a->log_time < b->log_time;
  });

  std::signal(SIGINT, onReplayStopSignal);
  std::signal(SIGTERM, onReplayStopSignal);
  dds::Participant participant(participantOptions(args, "pkm-replay"));
  std::map<std::uint16_t, std::unique_ptr<dds::RawWriter>> writers;
  for (const mcap::Message* m : order) {
    if (writers.count(m->channel_id) != 0) continue;
    const TopicInfo& t = *rec.topicOf(m->channel_id);
    const std::string type = visitTopicType(t, [](auto tag) {
      return std::string(dds::MessageType<typename decltype(tag)::type>::name());
    });
    writers[m->channel_id] =
        std::make_unique<dds::RawWriter>(participant, t.name, type, t.profile("writer", lockstep));
  }
  const auto wait_until = std::chrono::steady_clock::now() + wait_readers;
  for (const auto& [id, w] : writers) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        wait_until - std::chrono::steady_clock::now());
    if (left.count() <= 0 || g_stop) break;
    w->waitForReaders(1, left);
  }
  std::fprintf(stderr, "pkm replay: %zu samples on %zu topic(s), %.1f s at rate %g, domain %d\n",
               order.size(), writers.size(),
               static_cast<double>(order.back()->log_time - order.front()->log_time) * 1e-9 / rate,
               rate, participant.domain());
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t t0 = order.front()->log_time;
  std::size_t sent = 0, refused = 0;
  for (const mcap::Message* m : order) {
    if (g_stop) break;
    const auto due = start + std::chrono::nanoseconds(static_cast<long long>(
                                 static_cast<double>(m->log_time - t0) / rate));
    std::this_thread::sleep_until(due);
    if (writers[m->channel_id]->write(m->data.data(), m->data.size())) {
      ++sent;
    } else {
      ++refused;
    }
  }
  for (const auto& [id, w] : writers) w->waitForAcknowledgments(std::chrono::milliseconds(500));
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("pkm replay: %zu samples published in %.2f s%s\n", sent, took,
              g_stop ? " (interrupted)" : "");
  if (refused > 0) {
    std::fprintf(stderr, "pkm replay: error: Fast DDS refused %zu samples\n", refused);
    return 1;
  }
  return 0;
}

}  // namespace pkm::cli
