// Child processes of a HIL run (see child_process.hpp).
#include "hal/sim/hil/runner/child_process.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace vigil::hil {

ChildProcess::ChildProcess(std::string name, const std::vector<std::string>& argv,
                           const std::string& log_path, int keep_fd)
    : name_(std::move(name)), log_(log_path) {
  const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) throw std::runtime_error(log_path + ": " + std::strerror(errno));
  std::vector<char*> args;
  for (const auto& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    ::close(log);
    throw std::runtime_error(name_ + ": fork: " + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: own process group (the terminal's Ctrl-C goes to the runner, which stops us in
    // order), and die with the runner.
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(126);  // the runner died before prctl
    dup2(log, STDOUT_FILENO);
    dup2(log, STDERR_FILENO);
    if (keep_fd >= 0) fcntl(keep_fd, F_SETFD, 0);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::signal(SIGPIPE, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "vigil-hil: exec %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  ::close(log);
  setpgid(pid, pid);  // also from the parent: no race with the first signal
  pid_ = pid;
}

ChildProcess::~ChildProcess() {
  if (!poll()) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
}

bool ChildProcess::poll() {
  if (reaped_) return true;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == 0) return false;
  reaped_ = true;
  if (r == pid_) {
    if (WIFEXITED(status)) exit_code_ = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) signal_ = WTERMSIG(status);
  }
  return true;
}

bool ChildProcess::signal(int sig) {
  if (poll()) return false;
  return ::kill(pid_, sig) == 0;
}

std::string ChildProcess::describe() const {
  if (!reaped_) return "running";
  if (exit_code_) return "exit " + std::to_string(*exit_code_);
  if (signal_) return std::string("killed by ") + sigabbrev_np(*signal_);
  return "gone";
}

std::vector<std::string> stop_all(std::vector<ChildProcess*> children, double grace_s) {
  for (ChildProcess* c : children) {
    if (c->signal(SIGTERM)) c->signal(SIGCONT);
  }
  timespec start{};
  clock_gettime(CLOCK_MONOTONIC, &start);
  for (;;) {
    bool all = true;
    for (ChildProcess* c : children)
      all = c->poll() && all;
    if (all) return {};
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    const double waited = static_cast<double>(now.tv_sec - start.tv_sec) +
                          static_cast<double>(now.tv_nsec - start.tv_nsec) * 1e-9;
    if (waited >= grace_s) break;
    timespec nap{0, 10'000'000};
    nanosleep(&nap, nullptr);
  }
  std::vector<std::string> killed;
  for (ChildProcess* c : children) {
    if (c->signal(SIGKILL)) {
      killed.push_back(c->name());
      while (!c->poll()) {
        timespec nap{0, 1'000'000};
        nanosleep(&nap, nullptr);
      }
    }
  }
  return killed;
}

}  // namespace vigil::hil
