// pkm record: every pkm topic (or a list) into an MCAP file, the samples as Fast DDS sent them.

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include "cli_common.hpp"
#include "dds_cli_options.hpp"
#include "dds_message_json.hpp"
#include "dds_topic_table.hpp"
#include "mcap_recording.hpp"
#include "pkm/dds/raw_endpoint.hpp"
#include "pkm/mcap/writer.hpp"
#include "stack_client_names.hpp"

namespace pkm::cli {

void declareRecord(CLI::App& c) {
  cmdline::setProse(
      c,
      "Records every pkm topic (or those of --topics) into an MCAP file (https://mcap.dev), the\n"
      "container Foxglove and rosbag2 read: one omgidl schema per IDL type (the text of\n"
      "idl/pkm_msgs.idl), one channel per topic named as on the wire, message encoding 'cdr'\n"
      "(each sample exactly as its writer serialised it, encapsulation header included),\n"
      "log_time = when pkm record received it, publish_time = the writer's source timestamp\n"
      "(both ns since the Unix epoch). Uncompressed chunks (128 KiB, or what came in a second),\n"
      "each with its message indexes; a summary (schemas, channels, statistics, chunk index)\n"
      "so that readers can seek. With ROS 2 names (--ros2-names, PKM_ROS2_NAMES=1), as rosbag2\n"
      "records: one ros2msg schema per message of the ROS 2 interface package idl/ros2/pkm\n"
      "(pkm/msg/EndEffectorState: its .msg text and those it uses), channels named as ROS 2\n"
      "topics (/pkm/ee_state), the same CDR.\n"
      "A progress line goes to stderr once a second. Ctrl-C / SIGTERM (or --duration) finish the\n"
      "file. If writing fails (disk full, file-size limit), pkm record stops with an error and\n"
      "exit 1, and the file is finished with the chunks that fitted (a valid MCAP file).\n"
      "Cyclic and event topics are read with 'recorder_reader' (best-effort, deep history, no\n"
      "deadline: matches real-time and lock-step writers alike), state topics with their own\n"
      "reliable, transient-local reader profile (the current value is recorded at once).\n");
  cmdline::value(c, "out", "RUN.mcap",
                 "the MCAP file (created or truncated; exit 1 if it cannot be)")
      ->required();
  cmdline::value(c, "duration", "S", "stop after S seconds")->default_str("until Ctrl-C");
  cmdline::value(c, "topics", "LIST",
                 "comma-separated topics (joint_state or pkm/joint_state; see pkm topics)");
  cmdline::flag(c, "lockstep",
                "the stack runs in lock-step (noted in the file; the readers match either way)");
  declareDdsOptions(c);
}

namespace {

std::atomic<bool> g_stop{false};
extern "C" void onRecordStopSignal(int) {
  g_stop = true;
}

struct Sample {
  std::uint16_t channel;
  std::uint64_t log_time, publish_time;
  std::vector<std::uint8_t> data;
};

/// The hand-off from the Fast DDS threads (copy and notify) to the writing thread.
class SampleQueue {
 public:
  void push(Sample s) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(std::move(s));
      high_ = std::max(high_, queue_.size());
    }
    cv_.notify_one();
  }
  /// Waits up to `timeout` for samples; returns what is there.
  std::deque<Sample> take(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return !queue_.empty(); });
    std::deque<Sample> out;
    out.swap(queue_);
    return out;
  }
  std::size_t highWater() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return high_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Sample> queue_;
  std::size_t high_ = 0;
};

std::string readerProfile(const dds::Participant& participant, const TopicInfo& t) {
  if (t.stateful) return t.profile("reader", false);
  try {
    participant.requireReaderProfile("recorder_reader");
    return "recorder_reader";
  } catch (const dds::DdsError&) {
    // A profiles file of a site's own without recorder_reader: the lock-step reader profile of
    // a cyclic topic (no deadline), the topic's own reader otherwise.
    return t.profile("reader", t.cyclic);
  }
}

std::string megabytes(std::uint64_t bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f MB", static_cast<double>(bytes) / 1e6);
  return b;
}

}  // namespace

int runRecord(const Args& args) {
  const std::string out = args.get("out");
  const bool has_duration = args.has("duration");
  const auto duration = secondsOption(args, "duration", 1.0);
  std::vector<const TopicInfo*> topics;
  if (args.has("topics")) {
    for (const auto& name : args.list("topics")) {
      const TopicInfo* t = &findTopic(name);
      if (std::find(topics.begin(), topics.end(), t) == topics.end()) topics.push_back(t);
    }
  } else {
    for (const auto& t : topicTable()) topics.push_back(&t);
  }

  // A file-size limit must make write() fail (EFBIG), not kill the process (SIGXFSZ).
  ::signal(SIGXFSZ, SIG_IGN);
  std::unique_ptr<mcap::Writer> writer;
  try {
    writer = std::make_unique<mcap::Writer>(out, mcap::WriterOptions{"", "pkm record", 128 * 1024});
  } catch (const mcap::McapError& e) {
    throw std::runtime_error(out + ": " + e.what());
  }
  std::signal(SIGINT, onRecordStopSignal);
  std::signal(SIGTERM, onRecordStopSignal);

  dds::Participant participant(participantOptions(args, "pkm-record"));
  SampleQueue queue;
  std::atomic<std::uint64_t> received{0};
  std::vector<std::unique_ptr<dds::RawReader>> readers;
  std::vector<std::uint64_t> per_channel(topics.size(), 0);
  try {
    std::map<std::string, std::uint16_t> schema_ids;
    for (std::size_t i = 0; i < topics.size(); ++i) {
      const TopicInfo& t = *topics[i];
      const std::string profile = readerProfile(participant, t);
      const auto channel = static_cast<std::uint16_t>(i);
      const std::string type = visitTopicType(t, [](auto tag) {
        return std::string(dds::MessageType<typename decltype(tag)::type>::name());
      });
      auto reader = std::make_unique<dds::RawReader>(
          participant, t.name, type, profile,
          [&queue, &received, channel](const dds::RawSample& s) {
            queue.push({channel, static_cast<std::uint64_t>(s.reception_time_ns),
                        static_cast<std::uint64_t>(s.source_time_ns),
                        std::vector<std::uint8_t>(s.data, s.data + s.size)});
            ++received;
          });
      // The omgidl schema is named by the IDL's full type name (what the IDL text defines);
      // the channel by the topic and type names the participant uses on the wire. With ROS 2
      // names, as rosbag2 records: the ros2msg schema of the interface package's message
      // (pkm/msg/EndEffectorState) and the ROS 2 topic name (/pkm/ee_state).
      auto it = schema_ids.find(t.type);
      if (it == schema_ids.end()) {
        std::uint16_t id = 0;
        if (participant.ros2Names()) {
          const Ros2MsgSchema ros2 = ros2MsgSchema(t.type);
          id = writer->addSchema(ros2.name, "ros2msg", ros2.text);
        } else {
          id = writer->addSchema(t.type, "omgidl", pkmIdlText());
        }
        it = schema_ids.emplace(t.type, id).first;
      }
      writer->addChannel(it->second,
                         participant.ros2Names() ? ros2ChannelTopic(t.name) : reader->topicName(),
                         "cdr",
                         {{kMetaPkmTopic, t.name},
                          {kMetaDdsType, reader->typeName()},
                          {kMetaQosProfile, profile},
                          {"lockstep", args.has("lockstep") ? "true" : "false"}});
      readers.push_back(std::move(reader));
    }
  } catch (const mcap::McapError& e) {
    throw std::runtime_error(out + ": " + e.what());
  }
  std::fprintf(stderr, "pkm record: recording %zu topic(s) on domain %d into %s%s\n", topics.size(),
               participant.domain(), out.c_str(), has_duration ? "" : " (Ctrl-C to stop)");

  // The writing thread: everything that touches the file.
  std::atomic<bool> writing{true};
  std::atomic<std::uint64_t> bytes_written{writer->bytesWritten()};
  std::string write_error;
  std::thread file_thread([&] {
    auto next_chunk = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    for (;;) {
      auto batch = queue.take(std::chrono::milliseconds(100));
      if (batch.empty() && !writing) break;
      for (auto& s : batch) {
        if (!write_error.empty()) break;
        try {
          writer->write(s.channel, s.log_time, s.publish_time, s.data.data(), s.data.size());
          ++per_channel[s.channel];
        } catch (const mcap::McapError& e) {
          write_error = e.what();
          g_stop = true;
        }
      }
      // A chunk at least once a second, so that a failure loses at most a second.
      if (write_error.empty() && std::chrono::steady_clock::now() >= next_chunk) {
        try {
          writer->endChunk();
        } catch (const mcap::McapError& e) {
          write_error = e.what();
          g_stop = true;
        }
        next_chunk = std::chrono::steady_clock::now() + std::chrono::seconds(1);
      }
      bytes_written = writer->bytesWritten();
    }
  });

  const bool tty = isatty(STDERR_FILENO) != 0;
  const auto start = std::chrono::steady_clock::now();
  auto next_progress = start + std::chrono::seconds(1);
  std::uint64_t last_count = 0;
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto now = std::chrono::steady_clock::now();
    if (has_duration && now - start >= duration) break;
    if (now >= next_progress) {
      const std::uint64_t n = received;
      const double s = std::chrono::duration<double>(now - start).count();
      std::fprintf(stderr, "pkm record: %.0f s, %llu samples (%llu/s), %s written%s", s,
                   static_cast<unsigned long long>(n),
                   static_cast<unsigned long long>(n - last_count),
                   megabytes(bytes_written).c_str(), tty ? "    \r" : "\n");
      last_count = n;
      next_progress += std::chrono::seconds(1);
    }
  }
  readers.clear();  // no more callbacks
  writing = false;
  file_thread.join();
  if (tty) std::fprintf(stderr, "\n");
  std::uint64_t total = 0;
  for (auto n : per_channel) total += n;
  if (!write_error.empty()) {
    try {
      writer->close();
    } catch (const mcap::McapError&) {  // already finished with what fitted
    }
    throw std::runtime_error(out + ": " + write_error + "; recording stopped, the file holds " +
                             std::to_string(writer->messageCount() - writer->messagesLost()) +
                             " of " + std::to_string(received.load()) +
                             " samples received (a valid MCAP file)");
  }
  try {
    writer->close();
  } catch (const mcap::McapError& e) {
    throw std::runtime_error(out + ": " + e.what() + "; the file holds " +
                             std::to_string(writer->messageCount() - writer->messagesLost()) +
                             " samples (a valid MCAP file)");
  }
  std::printf("pkm record: %llu samples in %s (%s)\n", static_cast<unsigned long long>(total),
              out.c_str(), megabytes(writer->bytesWritten()).c_str());
  for (std::size_t i = 0; i < topics.size(); ++i) {
    std::printf("  %-24s %llu\n", topics[i]->name, static_cast<unsigned long long>(per_channel[i]));
  }
  std::printf("  (queue high-water mark %zu samples)\n", queue.highWater());
  return 0;
}

}  // namespace pkm::cli
