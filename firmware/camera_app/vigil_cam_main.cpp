// vigil-cam: the smart camera's application. Captures through the board's HAL backend, runs the
// per-camera pipeline to its processing level, sends to the gateway; runs standalone when no
// gateway answers. Exit status: 0 done, 1 runtime failure, 2 bad command line or configuration.
#include <sys/resource.h>

#include <csignal>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "firmware/camera_app/camera_setup.hpp"
#include "firmware/camera_app/cli.hpp"
#include "shared/config/error.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;

void on_signal(int) {
  g_stop = 1;
}

double peak_memory_mib() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

void print_summary(const vigil::firmware::CameraRuntime& rt) {
  using namespace vigil::firmware;
  const CameraCycle& c = *rt.cycle;
  const CycleCounters& n = c.counters();
  const auto src = rt.source->stats();
  std::printf(
      "vigil-cam %s (node %u, %s backend, level %d): %llu frames, %llu dropped, "
      "%llu corrupt, %llu capacity overflows, %llu timeouts\n",
      rt.camera_id.c_str(), rt.node_id, std::string(rt.source->info().backend).c_str(),
      rt.pipeline->settings().level, static_cast<unsigned long long>(n.frames),
      static_cast<unsigned long long>(src.dropped),
      static_cast<unsigned long long>(n.corrupt_frames),
      static_cast<unsigned long long>(n.overflow_frames),
      static_cast<unsigned long long>(n.timeouts));
  std::printf("frames per level:");
  for (int l = 0; l <= 5; ++l) {
    std::printf(" L%d=%llu", l, static_cast<unsigned long long>(n.level_frames[l]));
  }
  std::printf("\n");
  const SenderCounters& s = c.sender().counters();
  const bool standalone = c.control().robot().sequence == vigil::wire::kNoRobotState;
  std::printf(
      "sent %llu messages in %llu datagrams (%llu dropped, %llu refused); gateway %s: "
      "%s; %llu robot states, %llu configurations (%llu applied, %llu rejected), %llu "
      "wire faults\n",
      static_cast<unsigned long long>(s.messages), static_cast<unsigned long long>(s.datagrams),
      static_cast<unsigned long long>(s.datagrams_dropped),
      static_cast<unsigned long long>(s.refused), rt.gateway.c_str(),
      standalone ? "no answer, standalone" : "answering",
      static_cast<unsigned long long>(c.control().counters().robot_states),
      static_cast<unsigned long long>(c.control().counters().configurations),
      static_cast<unsigned long long>(n.configs_applied),
      static_cast<unsigned long long>(n.configs_rejected),
      static_cast<unsigned long long>(c.control().wire_faults()));
  if (n.fallback_robot_frames > 0) {
    std::printf("robot state from the scenario trajectory (standalone) in %llu frames\n",
                static_cast<unsigned long long>(n.fallback_robot_frames));
  }
  std::printf("%-18s %8s %10s %10s %10s\n", "stage", "samples", "median_us", "p99_us", "max_us");
  for (const StageSummary& st : c.stage_stats().summary()) {
    if (st.samples == 0) continue;
    std::printf("%-18s %8zu %10.1f %10.1f %10.1f\n", st.name.c_str(), st.samples, st.median_us,
                st.p99_us, st.max_us);
  }
  if (c.stage_stats().wrapped()) std::printf("(percentiles over the most recent frames)\n");
  std::printf("peak memory: %.1f MiB\n", peak_memory_mib());
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vigil::firmware;
  CliOptions options;
  try {
    options = parse_cli(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "vigil-cam: %s\n%s", e.what(), usage());
    return 2;
  }
  if (options.help) {
    std::printf("%s", usage());
    return 0;
  }
  std::unique_ptr<CameraRuntime> rt;
  try {
    rt = set_up_camera(options);
  } catch (const vigil::config::Error& e) {
    std::fprintf(stderr, "vigil-cam: %s\n", e.what());
    return 2;
  } catch (const SetupError& e) {
    std::fprintf(stderr, "vigil-cam: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vigil-cam: start-up failed: %s\n", e.what());
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::printf("vigil-cam %s: learned the background from %d frames; running at level %d\n",
              rt->camera_id.c_str(), rt->learned_frames, rt->pipeline->settings().level);
  std::fflush(stdout);
  int status = 0;
  try {
    std::uint64_t errors_in_a_row = 0;
    const std::uint64_t limit = options.frames.value_or(~std::uint64_t{0});
    while (g_stop == 0 && rt->cycle->counters().frames < limit) {
      const CycleOutcome out = rt->cycle->run_once();
      if (out == CycleOutcome::kEnd) break;
      if (out == CycleOutcome::kError) {
        // A failing device: reported in the status message every cycle; give up after a while.
        if (++errors_in_a_row == 50) {
          std::fprintf(stderr, "vigil-cam: capture failed 50 times in a row: %s\n",
                       std::string(rt->source->last_error()).c_str());
          status = 1;
          break;
        }
        continue;
      }
      errors_in_a_row = 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vigil-cam: %s\n", e.what());
    status = 1;
  }
  print_summary(*rt);
  return status;
}
