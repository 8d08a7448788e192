// statistics_monitor: a Fast DDS statistics monitor attached to a running stack (issue 13), for
// measurements (what a monitor costs the loop) and for looking at what the statistics writers
// deliver. Subscribes to every _fastdds_statistics_* topic (or the history latency only) for S
// seconds or until SIGINT / SIGTERM, then prints each history-latency writer -> reader pair it
// heard (reader participant, topics, samples, first arrival) and the samples of every topic.
//
//   statistics_monitor [--domain D] [--seconds S] [--dds-profiles FILE] [--history-only]
//                      [--reliable]
// --reliable: Fast DDS's recommended statistics reader QoS, as Fast DDS Monitor reads (see
// statistics_monitor.hpp for why the default is best effort).

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "statistics_monitor.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

int usage(const char* why) {
  std::fprintf(stderr,
               "statistics_monitor: %s\nusage: statistics_monitor [--domain D] [--seconds S] "
               "[--dds-profiles FILE] [--history-only] [--reliable]\n",
               why);
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  int domain = 0;
  double seconds = 10;
  std::string profiles = PKM_PROFILES;
  bool all_topics = true;
  bool reliable = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    char* end = nullptr;
    if (a == "--domain" && has_value) {
      const long d = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || d < 0 || d > 232) return usage("--domain: not a domain id 0..232");
      domain = static_cast<int>(d);
    } else if (a == "--seconds" && has_value) {
      seconds = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(seconds > 0)) return usage("--seconds: not a positive number");
    } else if (a == "--dds-profiles" && has_value) {
      profiles = argv[++i];
    } else if (a == "--history-only") {
      all_topics = false;
    } else if (a == "--reliable") {
      reliable = true;
    } else {
      return usage(("unknown or incomplete argument '" + a + "'").c_str());
    }
  }
  auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(profiles) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "statistics_monitor: %s: the Fast DDS XML profiles do not load\n",
                 profiles.c_str());
    return 1;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  {
    pkm::test::StatisticsMonitor monitor(domain, "pkm-statistics-monitor", all_topics, reliable);
    if (!monitor.error().empty()) {
      std::fprintf(stderr, "statistics_monitor:%s\n", monitor.error().c_str());
      return 1;
    }
    std::printf("statistics_monitor: domain %d, %s, %s readers, %.0f s\n", domain,
                all_topics ? "every statistics topic" : "history latency only",
                reliable ? "reliable" : "best-effort", seconds);
    std::fflush(stdout);
    while (g_stop == 0 && monitor.secondsSinceStart() < seconds) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));  // a tool's idle wait
    }
    namespace st = eprosima::fastdds::statistics;
    for (const auto& [key, p] : monitor.pairs()) {
      std::printf("pair %-16s %-24s -> %-24s samples %7ld first %6.2f s last %.0f ns\n",
                  p.reader_participant.c_str(),
                  p.writer_topic.empty() ? "?" : p.writer_topic.c_str(),
                  p.reader_topic.empty() ? "?" : p.reader_topic.c_str(), p.samples, p.first_s,
                  static_cast<double>(p.last_ns));
    }
    for (const char* t :
         {st::HISTORY_LATENCY_TOPIC, st::NETWORK_LATENCY_TOPIC, st::PUBLICATION_THROUGHPUT_TOPIC,
          st::SUBSCRIPTION_THROUGHPUT_TOPIC, st::RTPS_SENT_TOPIC, st::RTPS_LOST_TOPIC,
          st::RESENT_DATAS_TOPIC, st::HEARTBEAT_COUNT_TOPIC, st::ACKNACK_COUNT_TOPIC,
          st::NACKFRAG_COUNT_TOPIC, st::GAP_COUNT_TOPIC, st::DATA_COUNT_TOPIC,
          st::PDP_PACKETS_TOPIC, st::EDP_PACKETS_TOPIC, st::DISCOVERY_TOPIC, st::SAMPLE_DATAS_TOPIC,
          st::PHYSICAL_DATA_TOPIC}) {
      std::printf("topic %-44s samples %ld\n", t, monitor.samplesOf(t));
    }
  }
  return 0;
}
