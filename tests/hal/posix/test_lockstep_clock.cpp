// The lockstep clock (hal/posix/lockstep_clock.hpp): time never advances while a participant is
// awake, it advances to the smallest wake time, exited, freed and paused participants do not
// hold it, a pending slot holds it until its participant registers late, release ends every
// wait; the same with forked processes (what a participant wrote before sleeping is readable by
// the master once it sees it asleep); bad files, slots and FILE:SLOT texts give clear errors.
// Waits are bounded generously (the machine is noisy); no upper bound on time is asserted.
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "hal/posix/lockstep_clock.hpp"

namespace vigil::posix {
namespace {

#if defined(__aarch64__)
// The lockstep clock is the host simulator's (vigil-hil runs on the host, never on a camera
// board), and qemu-user, which runs this cross build's tests, does not deliver its shared
// futex wake-ups between two mappings of the clock file: the waits hang. Visible, not silent.
TEST(LockstepClock, HostOnly) {
  GTEST_SKIP() << "lockstep clock: host simulator only; qemu-user hangs on its shared futexes";
}
#else

constexpr std::uint64_t kWait = 10'000'000'000;  // 10 s: "forever" on a loaded machine

std::string temp_path(const char* name) {
  return ::testing::TempDir() + "lockstep_" + name + "_" + std::to_string(getpid());
}

std::unique_ptr<LockstepMaster> make_master(const std::string& path, int slots,
                                            std::uint64_t start = 1000) {
  std::string error;
  auto m = LockstepMaster::create(path, slots, start, error);
  EXPECT_TRUE(m) << error;
  return m;
}

std::unique_ptr<LockstepClock> join(const std::string& path, int slot) {
  std::string error;
  auto c = LockstepClock::open(path, slot, error);
  EXPECT_TRUE(c) << error;
  return c;
}

TEST(LockstepClock, TimeDoesNotAdvanceWhileAParticipantIsAwake) {
  const std::string path = temp_path("awake");
  auto m = make_master(path, 2);
  auto a = join(path, 0);
  auto b = join(path, 1);
  EXPECT_EQ(a->now_ns(), 1000u);
  std::thread ta([&] { a->sleep_until(2000); });
  // b has registered but not slept: it is running, so time must wait for it.
  ASSERT_FALSE(m->wait_all_asleep(100'000'000));
  EXPECT_FALSE(m->all_asleep());
  EXPECT_EQ(m->now_ns(), 1000u);
  EXPECT_EQ(a->now_ns(), 1000u);
  std::thread tb([&] { b->sleep_until(1500); });
  ASSERT_TRUE(m->wait_all_asleep(kWait));
  ASSERT_TRUE(m->next_wake());
  EXPECT_EQ(*m->next_wake(), 1500u);  // the smallest wake time
  m->advance_to(*m->next_wake());
  tb.join();  // b wakes at 1500 ...
  EXPECT_EQ(b->now_ns(), 1500u);
  EXPECT_FALSE(m->all_asleep());  // ... and is running again
  b->leave();
  ASSERT_TRUE(m->wait_all_asleep(kWait));
  EXPECT_EQ(*m->next_wake(), 2000u);
  m->advance_to(2000);
  ta.join();
  EXPECT_EQ(a->now_ns(), 2000u);
  std::remove(path.c_str());
}

TEST(LockstepClock, SleepUntilAPassedTimeReturnsAtOnce) {
  const std::string path = temp_path("passed");
  auto m = make_master(path, 1, 5000);
  auto a = join(path, 0);
  a->sleep_until(5000);
  a->sleep_until(10);
  EXPECT_EQ(a->now_ns(), 5000u);
  EXPECT_FALSE(m->all_asleep());  // never published a later wake time: still running
  std::remove(path.c_str());
}

TEST(LockstepClock, ExitedAndFreedParticipantsDoNotHoldTime) {
  const std::string path = temp_path("exited");
  auto m = make_master(path, 3);
  auto a = join(path, 0);
  auto b = join(path, 1);
  m->expect(2);  // a participant that never comes: freed by the master (it died)
  EXPECT_EQ(m->state(2), SlotState::kPending);
  std::thread ta([&] { a->sleep_until(3000); });
  b.reset();  // exits without ever sleeping
  EXPECT_EQ(m->state(1), SlotState::kExited);
  EXPECT_FALSE(m->wait_all_asleep(50'000'000));  // slot 2 pending
  m->free_slot(2);
  ASSERT_TRUE(m->wait_all_asleep(kWait));
  EXPECT_EQ(*m->next_wake(), 3000u);
  m->advance_to(3000);
  ta.join();
  a.reset();
  EXPECT_TRUE(m->all_asleep());
  EXPECT_FALSE(m->next_wake());  // nobody left
  std::remove(path.c_str());
}

TEST(LockstepClock, APendingSlotHoldsTimeUntilItsParticipantRegistersLate) {
  const std::string path = temp_path("late");
  auto m = make_master(path, 2);
  auto a = join(path, 0);
  m->expect(1);
  std::thread ta([&] { a->sleep_until(1100); });
  EXPECT_FALSE(m->wait_all_asleep(100'000'000));
  EXPECT_EQ(m->now_ns(), 1000u);
  auto b = join(path, 1);  // late: registers running
  EXPECT_EQ(m->state(1), SlotState::kActive);
  EXPECT_FALSE(m->all_asleep());
  std::thread tb([&] { b->sleep_until(1200); });
  ASSERT_TRUE(m->wait_all_asleep(kWait));
  m->advance_to(*m->next_wake());
  ta.join();
  EXPECT_EQ(m->now_ns(), 1100u);
  a->leave();
  ASSERT_TRUE(m->wait_all_asleep(kWait));
  m->advance_to(*m->next_wake());
  tb.join();
  EXPECT_EQ(b->now_ns(), 1200u);
  std::remove(path.c_str());
}

TEST(LockstepClock, APausedSlotCountsAsAsleepForever) {
  const std::string path = temp_path("paused");
  auto m = make_master(path, 2);
  auto a = join(path, 0);
  auto b = join(path, 1);  // running, but paused by the master (SIGSTOPped)
  m->set_paused(1, true);
  EXPECT_TRUE(m->paused(1));
  std::thread ta([&] { a->sleep_until(4000); });
  ASSERT_TRUE(m->wait_all_asleep(kWait));
  EXPECT_EQ(*m->next_wake(), 4000u);
  m->advance_to(4000);
  ta.join();
  m->set_paused(1, false);  // resumed: running again, time waits for it
  a->leave();
  EXPECT_FALSE(m->all_asleep());
  std::remove(path.c_str());
}

TEST(LockstepClock, ReleaseEndsEveryWaitAndTimeRunsOnTheWallClock) {
  const std::string path = temp_path("release");
  auto m = make_master(path, 1);
  auto a = join(path, 0);
  std::atomic<bool> back{false};
  std::thread ta([&] {
    a->sleep_until(1000 + 5'000'000);  // 5 ms after release at the latest
    back = true;
  });
  ASSERT_TRUE(m->wait_all_asleep(kWait));
  EXPECT_FALSE(back.load());
  m->release();
  ta.join();
  EXPECT_TRUE(back.load());
  EXPECT_GE(a->now_ns(), 1000u + 5'000'000u);
  const std::uint64_t t0 = a->now_ns();
  a->sleep_until(t0 + 1'000'000);
  EXPECT_GE(a->now_ns(), t0 + 1'000'000);
  std::remove(path.c_str());
}

TEST(LockstepClock, ForkedParticipantsStepInLockstep) {
  const std::string path = temp_path("fork");
  auto m = make_master(path, 2, 0);
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  m->expect(0);
  m->expect(1);
  // Kills and reaps what is left if an assertion ends the test early (no orphans hold stdout).
  struct Kids {
    std::vector<pid_t> pids;
    ~Kids() {
      for (pid_t p : pids) {
        if (p <= 0) continue;
        kill(p, SIGKILL);
        waitpid(p, nullptr, 0);
      }
    }
  } kids;
  for (int slot = 0; slot < 2; ++slot) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      std::string error;
      auto c = LockstepClock::open(path, slot, error);
      if (!c) _exit(3);
      // Participant `slot` ticks every (slot + 2) ns for 20 steps and writes the time it woke
      // at before sleeping again; slot 1 then hangs (to be killed and freed).
      const std::uint64_t period = static_cast<std::uint64_t>(slot) + 2;
      for (std::uint64_t k = 1; k <= 20; ++k) {
        const std::uint64_t now = c->now_ns();
        char line[64];
        const int n = std::snprintf(line, sizeof line, "%d %llu\n", slot,
                                    static_cast<unsigned long long>(now));
        if (write(fds[1], line, static_cast<std::size_t>(n)) != n) _exit(4);
        c->sleep_until(k * period);
      }
      if (slot == 1) pause();
      c.reset();  // leaves the slot (_exit runs no destructors)
      _exit(0);
    }
    kids.pids.push_back(pid);
  }
  close(fds[1]);
  std::string seen;
  char buf[4096];
  std::uint64_t last = 0;
  bool killed = false;
  while (true) {
    ASSERT_TRUE(m->wait_all_asleep(kWait)) << "a participant never slept at t=" << m->now_ns();
    // Everything written before the participants slept is readable now (pipe: synchronous).
    for (;;) {
      pollfd p{fds[0], POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0) break;
      const ssize_t n = read(fds[0], buf, sizeof buf);
      if (n <= 0) break;
      seen.append(buf, static_cast<std::size_t>(n));
    }
    const auto next = m->next_wake();
    if (!next) break;
    ASSERT_GT(*next, m->now_ns());
    last = *next;
    m->advance_to(*next);
    if (*next == 60 && !killed) {
      // Slot 1 is done with its 20 steps at t=60 and hangs (never asleep): kill it and free its
      // slot, as the runner does with a process that died.
      kill(kids.pids[1], SIGKILL);
      int st = 0;
      waitpid(kids.pids[1], &st, 0);
      kids.pids[1] = 0;
      m->free_slot(1);
      killed = true;
    }
  }
  int st = 0;
  waitpid(kids.pids[0], &st, 0);
  kids.pids[0] = 0;
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  EXPECT_EQ(m->state(0), SlotState::kExited);
  EXPECT_EQ(last, 60u);
  // Each participant woke at exactly its own ticks, in order.
  std::string want0, want1;
  for (std::uint64_t k = 0; k < 20; ++k) {
    want0 += "0 " + std::to_string(k * 2) + "\n";
    want1 += "1 " + std::to_string(k * 3) + "\n";
  }
  std::string got0, got1;
  std::size_t at = 0;
  while (at < seen.size()) {
    const std::size_t nl = seen.find('\n', at);
    const std::string line = seen.substr(at, nl - at + 1);
    (line[0] == '0' ? got0 : got1) += line;
    at = nl + 1;
  }
  EXPECT_EQ(got0, want0);
  EXPECT_EQ(got1, want1);
  close(fds[0]);
  std::remove(path.c_str());
}

TEST(LockstepClock, BadFilesAndSlotsAreClearErrors) {
  std::string error;
  EXPECT_FALSE(LockstepClock::open("/nonexistent/clock", 0, error));
  EXPECT_NE(error.find("/nonexistent/clock: lockstep: No such file"), std::string::npos) << error;

  const std::string junk = temp_path("junk");
  std::ofstream(junk) << std::string(4096, 'x');
  EXPECT_FALSE(LockstepClock::open(junk, 0, error));
  EXPECT_NE(error.find("not a lockstep clock file of version 1"), std::string::npos) << error;
  const std::string small = temp_path("small");
  std::ofstream(small) << "x";
  EXPECT_FALSE(LockstepClock::open(small, 0, error));
  EXPECT_NE(error.find("not a lockstep clock file (1 bytes)"), std::string::npos) << error;

  const std::string path = temp_path("slots");
  auto m = make_master(path, 2);
  EXPECT_FALSE(LockstepClock::open(path, 2, error));
  EXPECT_NE(error.find("slot 2 out of range 0..1"), std::string::npos) << error;
  auto a = join(path, 0);
  EXPECT_FALSE(LockstepClock::open(path, 0, error));
  EXPECT_NE(error.find("slot 0 is taken by process " + std::to_string(getpid())), std::string::npos)
      << error;
  a.reset();
  EXPECT_TRUE(LockstepClock::open(path, 0, error)) << "an exited slot can be taken again";
  EXPECT_THROW(m->expect(2), std::out_of_range);
  EXPECT_THROW(m->free_slot(-1), std::out_of_range);
  EXPECT_FALSE(LockstepMaster::create(path, 0, 0, error));
  EXPECT_NE(error.find("0 slots, expected 1..32"), std::string::npos) << error;
  EXPECT_FALSE(LockstepMaster::create("/nonexistent/dir/clock", 1, 0, error));
  EXPECT_NE(error.find("/nonexistent/dir/clock: lockstep: "), std::string::npos) << error;
  for (const std::string& p : {junk, small, path})
    std::remove(p.c_str());
}

TEST(LockstepClock, SpecParsing) {
  std::string error;
  const auto s = parse_lockstep_spec("/tmp/run:x/clock:3", error);
  ASSERT_TRUE(s) << error;
  EXPECT_EQ(s->path, "/tmp/run:x/clock");
  EXPECT_EQ(s->slot, 3);
  for (const char* bad : {"clock", ":3", "clock:", "clock:-1", "clock:32", "clock:1x"}) {
    EXPECT_FALSE(parse_lockstep_spec(bad, error)) << bad;
    EXPECT_NE(error.find(std::string("'") + bad + "'"), std::string::npos) << error;
  }
  EXPECT_NE(error.find("not an integer in 0..31"), std::string::npos) << error;
}

#endif  // __aarch64__

}  // namespace
}  // namespace vigil::posix
