// A stand-in for the four service executables, for the tests of `pkm launch`: installed in a
// bin directory as pkm-sim-gateway, pkm-estimator, pkm-controller and pkm-supervisor
// (symlinks), it takes its role from argv[0], accepts the services' common arguments and
// runs the matching fake of fake_stack.hpp at 100 Hz until SIGINT / SIGTERM.
// Environment (for the fault tests):
//   PKM_FAKE_PID_DIR=DIR        write DIR/<role>.pid
//   PKM_FAKE_EXIT=ROLE:CODE     ROLE exits with CODE after 50 steps
//   PKM_FAKE_STUBBORN=ROLE      ROLE ignores SIGINT / SIGTERM
//   PKM_FAKE_REJECT=1           the supervisor rejects every trajectory
//   PKM_FAKE_SILENT=ROLE        ROLE's writers exist but it publishes nothing

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>

#include "dds_fastdds_workaround.hpp"
#include "fake_stack.hpp"
#include "pkm/dds/participant.hpp"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) {
  g_stop = true;
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? "" : v;
}

}  // namespace

int main(int argc, char** argv) {
  std::string role = argv[0];
  role = role.substr(role.find_last_of('/') + 1);
  if (role == "pkm-sim-gateway")
    role = "gateway";
  else if (role.rfind("pkm-", 0) == 0)
    role = role.substr(4);
  pkm::dds::ParticipantOptions o;
  bool lockstep = false;
  long long cycles = 0;
  std::string rt_priority = "0";
  std::string plant;         // the sim gateway's --plant
  std::string cpus = "any";  // --cpus as given
  bool have_config = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--lockstep") {
      lockstep = true;
    } else if (i + 1 < argc && a == "--domain") {
      o.domain = std::atoi(argv[++i]);
    } else if (i + 1 < argc && a == "--dds-profiles") {
      o.profiles_file = argv[++i];
    } else if (i + 1 < argc && a == "--dds-participant") {
      o.participant_profile = argv[++i];
    } else if (i + 1 < argc && a == "--config") {
      have_config = true;
      ++i;
    } else if (i + 1 < argc && a == "--cycles") {
      cycles = std::atoll(argv[++i]);
    } else if (i + 1 < argc && a == "--rt-priority") {
      rt_priority = argv[++i];
    } else if (i + 1 < argc && a == "--cpus") {
      cpus = argv[++i];
    } else if (i + 1 < argc && a == "--plant" && role == "gateway") {
      plant = argv[++i];
    } else {
      std::cerr << "fake " << role << ": unknown argument " << a << "\n";
      return 1;
    }
  }
  if (!have_config) {
    std::cerr << "fake " << role << ": missing --config\n";
    return 1;
  }
  if (env("PKM_FAKE_STUBBORN") == role) {
    std::signal(SIGINT, SIG_IGN);
    std::signal(SIGTERM, SIG_IGN);
  } else {
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
  }
  if (const std::string dir = env("PKM_FAKE_PID_DIR"); !dir.empty()) {
    std::ofstream(dir + "/" + role + ".pid") << getpid() << "\n";
  }
  const bool silent = env("PKM_FAKE_SILENT") == role;
  int exit_code = -1;
  if (const std::string e = env("PKM_FAKE_EXIT"); e.rfind(role + ":", 0) == 0) {
    exit_code = std::atoi(e.c_str() + role.size() + 1);
  }
  o.name = "fake-" + role;
  pkm::stack_client::prebuildDdsTypes();
  pkm::dds::Participant p(o);
  std::printf("fake %s up on domain %d%s, rt-priority %s, participant profile %s, cpus %s\n",
              role.c_str(), p.domain(), lockstep ? " (lock-step)" : "", rt_priority.c_str(),
              o.participant_profile.empty() ? "(default)" : o.participant_profile.c_str(),
              cpus.c_str());
  std::fflush(stdout);
  std::fprintf(stderr, "fake %s: a line on stderr\n", role.c_str());
  if (!plant.empty()) std::printf("fake %s: plant %s\n", role.c_str(), plant.c_str());

  std::unique_ptr<pkm::test::FakeGateway> gateway;
  std::unique_ptr<pkm::test::FakeEstimator> estimator;
  std::unique_ptr<pkm::test::FakeController> controller;
  std::unique_ptr<pkm::test::FakeSupervisor> supervisor;
  if (role == "gateway")
    gateway = std::make_unique<pkm::test::FakeGateway>(p, lockstep);
  else if (role == "estimator")
    estimator = std::make_unique<pkm::test::FakeEstimator>(p, lockstep);
  else if (role == "controller")
    controller = std::make_unique<pkm::test::FakeController>(p, lockstep);
  else if (role == "supervisor") {
    pkm::test::FakeSupervisorOptions so;
    so.reject_all = env("PKM_FAKE_REJECT") == "1";
    supervisor = std::make_unique<pkm::test::FakeSupervisor>(p, so);
  } else {
    std::cerr << "fake service: unknown role '" << role << "'\n";
    return 1;
  }
  long long steps = 0;
  while (!g_stop) {
    if (supervisor) {
      supervisor->step();  // waits up to 10 ms for commands
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (silent) {
      ++steps;
      continue;
    }
    if (gateway) gateway->step();
    if (estimator) estimator->step();
    if (controller) controller->step();
    ++steps;
    if (exit_code >= 0 && steps == 50) {
      std::printf("fake %s: exiting with %d as told\n", role.c_str(), exit_code);
      return exit_code;
    }
    if (gateway && cycles > 0 && static_cast<long long>(gateway->cycle()) >= cycles) break;
  }
  std::printf("fake %s: stopped after %lld steps\n", role.c_str(), steps);
  return 0;
}
