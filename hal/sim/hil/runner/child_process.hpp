#pragma once
// The processes of a HIL run: started with fork/exec, each in its own process group, with
// PR_SET_PDEATHSIG so that they die with the runner however it ends (no orphans), stdout and
// stderr into a log file. Stopping: SIGTERM (after SIGCONT, in case a fault paused it), a bounded
// wait, then SIGKILL. Start-up code (allocates).
#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vigil::hil {

class ChildProcess {
 public:
  // Starts argv[0] (a path) with argv, output appended to log_path. `keep_fd` (>= 0) stays open
  // in the child (e.g. the SLCAN pty of vigil-gateway --can-fd). Throws std::runtime_error when
  // fork fails or the log cannot be opened; an exec failure shows as exit status 127 with the
  // reason in the log.
  ChildProcess(std::string name, const std::vector<std::string>& argv, const std::string& log_path,
               int keep_fd = -1);
  ~ChildProcess();  // kills (SIGKILL) and reaps a child still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }
  const std::string& log_path() const { return log_; }
  // Non-blocking: true once the child has exited (status then in exit_status()/signal()).
  bool poll();
  bool running() { return !poll(); }
  std::optional<int> exit_status() const { return exit_code_; }
  std::optional<int> term_signal() const { return signal_; }
  // Sends sig when still running. Returns false when it has already exited.
  bool signal(int sig);
  // "exit 0", "killed by SIGKILL", "running".
  std::string describe() const;

 private:
  std::string name_;
  std::string log_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  std::optional<int> exit_code_;
  std::optional<int> signal_;
};

// SIGCONT + SIGTERM to every running child, wait up to grace_s for all, then SIGKILL the rest and
// reap them. Returns the names of those that had to be killed.
std::vector<std::string> stop_all(std::vector<ChildProcess*> children, double grace_s);

}  // namespace vigil::hil
