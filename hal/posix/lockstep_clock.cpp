// The lockstep clock (see lockstep_clock.hpp): the shared file, the participant's sleep and the
// master's step.
#include "hal/posix/lockstep_clock.hpp"

#include <fcntl.h>
#include <linux/futex.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <climits>
#include <cstring>
#include <new>
#include <stdexcept>

namespace vigil::posix {
namespace {

std::uint64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

std::uint32_t* word(std::atomic<std::uint32_t>& a) {
  // A lock-free std::atomic<uint32_t> is a plain 32-bit word (static_assert in the header).
  return reinterpret_cast<std::uint32_t*>(&a);
}

// Shared (not FUTEX_PRIVATE): the word lives in a MAP_SHARED file mapping of several processes.
void futex_wait(std::atomic<std::uint32_t>& a, std::uint32_t expected, std::uint64_t timeout_ns) {
  timespec t{static_cast<time_t>(timeout_ns / 1'000'000'000u),
             static_cast<long>(timeout_ns % 1'000'000'000u)};
  syscall(SYS_futex, word(a), FUTEX_WAIT, expected, &t, nullptr, 0);
}

void futex_wake_all(std::atomic<std::uint32_t>& a) {
  syscall(SYS_futex, word(a), FUTEX_WAKE, INT_MAX, nullptr, nullptr, 0);
}

// Maps the clock file; on failure closes fd, says why in error and returns null.
LockstepLayout* map_file(int fd, const std::string& path, std::string& error) {
  void* p = mmap(nullptr, sizeof(LockstepLayout), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (p != MAP_FAILED) return static_cast<LockstepLayout*>(p);
  error = path + ": lockstep: mmap: " + std::strerror(errno);
  ::close(fd);
  return nullptr;
}

std::uint64_t released_now(const LockstepLayout& m) {
  return m.now_ns.load() + (mono_ns() - m.released_mono_ns.load());
}

}  // namespace

// Error texts are appended piece by piece: GCC 12 at -O3 warns (-Wrestrict, a false positive)
// on chains of "'" + std::string(...) + "'".
std::optional<LockstepSpec> parse_lockstep_spec(std::string_view text, std::string& error) {
  const std::size_t colon = text.rfind(':');
  std::string why;
  const std::string_view s = colon == std::string_view::npos ? text : text.substr(colon + 1);
  int slot = -1;
  if (colon == std::string_view::npos || colon == 0) {
    why = "expected FILE:SLOT";
  } else {
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), slot);
    if (s.empty() || ec != std::errc() || p != s.data() + s.size() || slot < 0 ||
        slot >= kLockstepMaxSlots) {
      why.append("slot '").append(s).append("' is not an integer in 0..");
      why.append(std::to_string(kLockstepMaxSlots - 1));
    }
  }
  if (why.empty()) return LockstepSpec{std::string(text.substr(0, colon)), slot};
  std::string msg;
  msg.reserve(text.size() + why.size() + 4);
  msg.push_back('\'');
  msg.append(text).append("': ").append(why);
  error = std::move(msg);
  return std::nullopt;
}

// ---- participant ----

std::unique_ptr<LockstepClock> LockstepClock::open(const std::string& path, int slot,
                                                   std::string& error) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  struct stat st {};
  if (fd < 0 || fstat(fd, &st) != 0) {
    error = path + ": lockstep: " + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return nullptr;
  }
  if (static_cast<std::size_t>(st.st_size) < sizeof(LockstepLayout)) {
    error =
        path + ": lockstep: not a lockstep clock file (" + std::to_string(st.st_size) + " bytes)";
    ::close(fd);
    return nullptr;
  }
  LockstepLayout* m = map_file(fd, path, error);
  if (m == nullptr) return nullptr;
  auto fail = [&](const std::string& why) -> std::unique_ptr<LockstepClock> {
    error = path + ": lockstep: " + why;
    munmap(m, sizeof(LockstepLayout));
    ::close(fd);
    return nullptr;
  };
  if (m->magic.load() != kLockstepMagic || m->version.load() != kLockstepVersion) {
    return fail("not a lockstep clock file of version " + std::to_string(kLockstepVersion));
  }
  const auto count = static_cast<int>(m->slot_count.load());
  if (slot < 0 || slot >= count) {
    return fail("slot " + std::to_string(slot) + " out of range 0.." + std::to_string(count - 1));
  }
  LockstepSlot& s = m->slots[slot];
  s.wake_ns.store(0);  // running until the first sleep
  std::uint32_t st_now = s.state.load();
  for (;;) {
    if (st_now == static_cast<std::uint32_t>(SlotState::kActive)) {
      return fail("slot " + std::to_string(slot) + " is taken by process " +
                  std::to_string(s.pid.load()));
    }
    if (s.state.compare_exchange_weak(st_now, static_cast<std::uint32_t>(SlotState::kActive))) {
      break;
    }
  }
  s.pid.store(static_cast<std::uint32_t>(getpid()));
  m->published.fetch_add(1);
  futex_wake_all(m->published);
  return std::unique_ptr<LockstepClock>(new LockstepClock(fd, m, slot));
}

LockstepClock::~LockstepClock() {
  leave();
  munmap(map_, sizeof(LockstepLayout));
  ::close(fd_);
}

void LockstepClock::leave() {
  if (left_) return;
  left_ = true;
  map_->slots[slot_].state.store(static_cast<std::uint32_t>(SlotState::kExited));
  map_->published.fetch_add(1);
  futex_wake_all(map_->published);
}

std::uint64_t LockstepClock::now_ns() const {
  if (map_->released.load() != 0) return released_now(*map_);
  return map_->now_ns.load();
}

void LockstepClock::sleep_until(std::uint64_t t_ns) {
  LockstepLayout& m = *map_;
  if (m.released.load() == 0) {
    if (t_ns <= m.now_ns.load()) return;
    m.slots[slot_].wake_ns.store(t_ns);
    m.published.fetch_add(1);
    futex_wake_all(m.published);
    for (;;) {
      // Generation first, then the time: a step between the two makes the futex wait return.
      const std::uint32_t gen = m.generation.load();
      if (m.released.load() != 0) break;
      if (m.now_ns.load() >= t_ns) return;
      futex_wait(m.generation, gen, 1'000'000'000u);  // bounded: re-checks `released`
    }
  }
  // Released: the wall clock from the release on.
  const std::uint64_t now = released_now(m);
  if (t_ns <= now) return;
  const std::uint64_t until = mono_ns() + (t_ns - now);
  const timespec ts{static_cast<time_t>(until / 1'000'000'000u),
                    static_cast<long>(until % 1'000'000'000u)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// ---- master ----

std::unique_ptr<LockstepMaster> LockstepMaster::create(const std::string& path, int slots,
                                                       std::uint64_t start_ns, std::string& error) {
  if (slots < 1 || slots > kLockstepMaxSlots) {
    error = path + ": lockstep: " + std::to_string(slots) + " slots, expected 1.." +
            std::to_string(kLockstepMaxSlots);
    return nullptr;
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0 || ftruncate(fd, sizeof(LockstepLayout)) != 0) {
    error = path + ": lockstep: " + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return nullptr;
  }
  LockstepLayout* m = map_file(fd, path, error);
  if (m == nullptr) return nullptr;
  // The zero-filled file is a valid object representation of the atomics (all lock-free).
  m = new (m) LockstepLayout{};
  m->slot_count.store(static_cast<std::uint32_t>(slots));
  m->now_ns.store(start_ns);
  m->version.store(kLockstepVersion);
  m->magic.store(kLockstepMagic);  // last: a participant that sees it sees the rest
  return std::unique_ptr<LockstepMaster>(new LockstepMaster(fd, m, slots));
}

LockstepMaster::~LockstepMaster() {
  release();
  munmap(map_, sizeof(LockstepLayout));
  ::close(fd_);
}

void LockstepMaster::check(int slot, const char* what) const {
  if (slot < 0 || slot >= slots_) {
    throw std::out_of_range(std::string("LockstepMaster::") + what + ": slot " +
                            std::to_string(slot) + " outside 0.." + std::to_string(slots_ - 1));
  }
}

std::uint64_t LockstepMaster::now_ns() const {
  if (map_->released.load() != 0) return released_now(*map_);
  return map_->now_ns.load();
}

SlotState LockstepMaster::state(int slot) const {
  check(slot, "state");
  return static_cast<SlotState>(map_->slots[slot].state.load());
}

void LockstepMaster::expect(int slot) {
  check(slot, "expect");
  std::uint32_t free = static_cast<std::uint32_t>(SlotState::kFree);
  map_->slots[slot].state.compare_exchange_strong(free,
                                                  static_cast<std::uint32_t>(SlotState::kPending));
}

void LockstepMaster::free_slot(int slot) {
  check(slot, "free_slot");
  map_->slots[slot].state.store(static_cast<std::uint32_t>(SlotState::kExited));
}

void LockstepMaster::set_paused(int slot, bool paused) {
  check(slot, "set_paused");
  const std::uint64_t bit = std::uint64_t{1} << slot;
  paused_ = paused ? paused_ | bit : paused_ & ~bit;
}

bool LockstepMaster::paused(int slot) const {
  check(slot, "paused");
  return (paused_ >> slot & 1u) != 0;
}

bool LockstepMaster::all_asleep() const {
  const std::uint64_t now = map_->now_ns.load();
  for (int i = 0; i < slots_; ++i) {
    if ((paused_ >> i & 1u) != 0) continue;
    const auto st = static_cast<SlotState>(map_->slots[i].state.load());
    if (st == SlotState::kPending) return false;
    if (st == SlotState::kActive && map_->slots[i].wake_ns.load() <= now) return false;
  }
  return true;
}

bool LockstepMaster::wait_all_asleep(std::uint64_t timeout_ns) const {
  const std::uint64_t end = mono_ns() + timeout_ns;
  for (;;) {
    // Counter first, then the slots: a change between the two makes the futex wait return.
    const std::uint32_t seen = map_->published.load();
    if (all_asleep()) return true;
    const std::uint64_t now = mono_ns();
    if (now >= end) return false;
    futex_wait(map_->published, seen, end - now);
  }
}

std::optional<std::uint64_t> LockstepMaster::next_wake() const {
  std::optional<std::uint64_t> best;
  for (int i = 0; i < slots_; ++i) {
    if ((paused_ >> i & 1u) != 0) continue;
    if (static_cast<SlotState>(map_->slots[i].state.load()) != SlotState::kActive) continue;
    const std::uint64_t w = map_->slots[i].wake_ns.load();
    if (!best || w < *best) best = w;
  }
  return best;
}

void LockstepMaster::advance_to(std::uint64_t t_ns) {
  if (map_->released.load() != 0 || t_ns <= map_->now_ns.load()) return;
  map_->now_ns.store(t_ns);
  map_->generation.fetch_add(1);
  futex_wake_all(map_->generation);
}

void LockstepMaster::release() {
  if (map_->released.load() != 0) return;
  map_->released_mono_ns.store(mono_ns());
  map_->released.store(1);
  map_->generation.fetch_add(1);
  futex_wake_all(map_->generation);
}

}  // namespace vigil::posix
