#include "pkm/process/cpus.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <stdexcept>
#include <thread>

namespace pkm::process {

namespace {

// A CPU number as written in a list: decimal digits only, below CPU_SETSIZE.
int cpuNumber(const std::string& word, const std::string& part) {
  if (word.empty() || word.size() > 5 ||
      !std::all_of(word.begin(), word.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    throw std::invalid_argument("'" + part + "' is not a CPU number or range N-M");
  }
  const int n = std::stoi(word);
  if (n >= CPU_SETSIZE) {
    throw std::invalid_argument("CPU " + word + " is beyond the largest this kernel's sets hold (" +
                                std::to_string(CPU_SETSIZE - 1) + ")");
  }
  return n;
}

}  // namespace

std::vector<int> allowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  return cpus;
}

std::vector<int> parseCpuList(const std::string& text) {
  if (text.empty()) throw std::invalid_argument("an empty CPU list");
  std::vector<int> cpus;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string part = text.substr(start, comma - start);
    const std::size_t dash = part.find('-');
    if (dash == std::string::npos) {
      cpus.push_back(cpuNumber(part, part));
    } else {
      const int lo = cpuNumber(part.substr(0, dash), part);
      const int hi = cpuNumber(part.substr(dash + 1), part);
      if (hi < lo)
        throw std::invalid_argument("'" + part + "' is a range that ends before it starts");
      for (int c = lo; c <= hi; ++c) cpus.push_back(c);
    }
    start = comma + 1;
  }
  std::sort(cpus.begin(), cpus.end());
  cpus.erase(std::unique(cpus.begin(), cpus.end()), cpus.end());
  return cpus;
}

std::vector<int> notAllowed(const std::vector<int>& cpus) {
  const std::vector<int> allowed = allowedCpus();
  std::vector<int> out;
  for (const int c : cpus) {
    if (!std::binary_search(allowed.begin(), allowed.end(), c)) out.push_back(c);
  }
  return out;
}

std::string formatCpuList(const std::vector<int>& cpus) {
  std::string out;
  for (std::size_t i = 0; i < cpus.size();) {
    std::size_t j = i;
    while (j + 1 < cpus.size() && cpus[j + 1] == cpus[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += std::to_string(cpus[i]);
    if (j > i) out += '-' + std::to_string(cpus[j]);
    i = j + 1;
  }
  return out;
}

std::vector<std::vector<int>> lastCpus(int n) {
  const std::vector<int> allowed = allowedCpus();
  std::vector<std::vector<int>> out;
  if (n <= 0 || allowed.size() < static_cast<std::size_t>(n)) return out;
  for (std::size_t i = allowed.size() - static_cast<std::size_t>(n); i < allowed.size(); ++i) {
    out.push_back({allowed[i]});
  }
  return out;
}

int pinTo(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (const int c : cpus) {
    if (c < 0 || c >= CPU_SETSIZE) return EINVAL;
    CPU_SET(c, &set);
  }
  return sched_setaffinity(0, sizeof set, &set) == 0 ? 0 : errno;
}

int schedFifoRefusal(int priority) {
  int refusal = 0;
  std::thread probe([&] {
    sched_param sp{};
    sp.sched_priority = priority;
    refusal = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);  // the errno, or 0
  });
  probe.join();
  return refusal;
}

}  // namespace pkm::process
