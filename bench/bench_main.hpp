#pragma once
// The main of the Google Benchmark benches, in place of BENCHMARK_MAIN(): `--help` / `-h`
// prints what the bench measures and Google Benchmark's flags (exit 0, nothing run); an
// option Google Benchmark does not know is one line on stderr and exit code 2, as for `pkm`.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>

namespace pkm::bench {

struct BenchHelp {
  const char* name = "";
  const char* summary = "";
};

inline BenchHelp& benchHelp() {
  static BenchHelp h;
  return h;
}

inline void printBenchHelp() {
  std::printf("usage: %s [--benchmark_filter=REGEX] [Google Benchmark flags]\n%s\n\n",
              benchHelp().name, benchHelp().summary);
  benchmark::PrintDefaultHelp();
}

inline int benchmarkMain(int argc, char** argv, const char* name, const char* summary) {
  benchHelp() = {name, summary};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "-h") == 0) {
      printBenchHelp();
      return 0;
    }
  }
  benchmark::Initialize(&argc, argv, printBenchHelp);  // --help: prints, exit(0)
  if (argc > 1) {  // what Initialize left is not a flag of Google Benchmark
    std::fprintf(stderr, "%s: unknown option '%s' (see %s --help)\n", name, argv[1], name);
    return 2;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace pkm::bench

/// main() of a bench: its name and one line of what it measures for --help.
#define PKM_BENCHMARK_MAIN(name, summary)                          \
  int main(int argc, char** argv) {                                \
    return ::pkm::bench::benchmarkMain(argc, argv, name, summary); \
  }
