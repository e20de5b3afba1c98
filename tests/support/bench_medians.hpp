#pragma once
// A Google Benchmark reporter that prints as usual and keeps, per benchmark function, the
// median aggregate (real and CPU time in the benchmark's unit, and every counter), so that a
// benchmark's main() can print ratios of ours against a reference measured in the same run.
// Run with repetitions and --benchmark_report_aggregates_only=true (or not: only "median"
// aggregates are kept).
#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

namespace vigil::test {

class MedianCollector : public benchmark::ConsoleReporter {
 public:
  struct Median {
    double real = 0.0;  // adjusted real time, in the benchmark's time unit
    double cpu = 0.0;   // adjusted CPU time, in the benchmark's time unit
    std::map<std::string, double> counters;
    // A counter's median, or `missing` when the benchmark did not set it.
    double counter(const std::string& name, double missing = -1.0) const {
      const auto it = counters.find(name);
      return it == counters.end() ? missing : it->second;
    }
  };

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Aggregate || r.aggregate_name != "median") continue;
      Median& m = medians_[r.run_name.function_name];
      m.real = r.GetAdjustedRealTime();
      m.cpu = r.GetAdjustedCPUTime();
      for (const auto& [k, v] : r.counters)
        m.counters[k] = v.value;
    }
    ConsoleReporter::ReportRuns(runs);
  }

  // The median of benchmark `name`, or nullptr when it did not run (filtered out).
  const Median* find(const std::string& name) const {
    const auto it = medians_.find(name);
    return it == medians_.end() ? nullptr : &it->second;
  }

 private:
  std::map<std::string, Median> medians_;
};

}  // namespace vigil::test

namespace vigil::test {

// Initialises Google Benchmark with `defaults` ahead of the command line (so that flags given
// there override them), runs every registered benchmark through `reporter`, shuts down.
// Returns false (after printing why) on an unrecognised argument.
inline bool run_benchmarks(int argc, char** argv, std::vector<std::string> defaults,
                           benchmark::BenchmarkReporter& reporter) {
  std::vector<char*> args = {argv[0]};
  for (std::string& d : defaults)
    args.push_back(d.data());
  for (int i = 1; i < argc; ++i)
    args.push_back(argv[i]);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return false;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return true;
}

}  // namespace vigil::test
