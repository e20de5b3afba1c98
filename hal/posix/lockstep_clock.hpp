#pragma once
// The deterministic lockstep clock of a simulated run (vigil-hil, issue 5: "the simulator drives
// time"): a hal::Clock over a small shared-memory file (mmap) that holds one global simulated
// time and a fixed number of participant slots. Simulated time advances only when every
// participant has finished its work for the current instant, so a run is the same however slow
// the machine or the build is.
//
// Protocol. A participant (LockstepClock, one per process: vigil-cam, vigil-gateway,
// vigil-robot-sim) registers in its slot; sleep_until(t) publishes "asleep until t" in the slot
// and blocks (futex on a generation word) until the global time is >= t; now_ns() reads the
// global time. A participant is *asleep* when its published wake time is later than the global
// time, otherwise it is running. The time master (LockstepMaster, the runner) waits until every
// expected or registered participant is asleep, delivers what they sent (its relays), then moves
// the time to the smallest wake time and wakes the sleepers. Slots: free (ignored), pending
// (expected by the master, not registered yet: time waits for it), active, exited (ignored). A
// participant marks its slot exited when it ends; the master frees the slot of one that died.
// The master can hold a slot "paused" (a SIGSTOPped process: asleep forever, time goes on).
// Release: at the end of a run the master lets time run on the wall clock from where it stands
// (now = time at release + CLOCK_MONOTONIC elapsed since), so participants never block forever.
//
// Memory ordering: every shared field is a lock-free, address-free std::atomic in the mapping
// (static_asserts below), accessed with sequentially consistent operations: the protocol is a
// Dekker-style handshake (a participant stores its wake time then loads the time; the master
// loads the wake times then stores the time), which acquire/release alone does not order. The
// futex words are re-read after every wake-up, so spurious wake-ups and EINTR are harmless.
// Everything a participant did before publishing its wake time (sends on sockets and ptys)
// happens before the master's load that sees it asleep.
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "hal/api/clock.hpp"

namespace vigil::posix {

inline constexpr std::uint64_t kLockstepMagic = 0x4b434f5453504b4cull;  // "LKPSTOCK"
inline constexpr std::uint32_t kLockstepVersion = 1;
inline constexpr int kLockstepMaxSlots = 32;

enum class SlotState : std::uint32_t { kFree = 0, kPending = 1, kActive = 2, kExited = 3 };

// The file's layout (shared by the processes of one build; magic and version guard it).
struct LockstepSlot {
  std::atomic<std::uint32_t> state;  // SlotState
  std::atomic<std::uint32_t> pid;    // the registered process (diagnostics)
  std::atomic<std::uint64_t> wake_ns;
};
struct LockstepLayout {
  std::atomic<std::uint64_t> magic;
  std::atomic<std::uint32_t> version;
  std::atomic<std::uint32_t> slot_count;
  std::atomic<std::uint64_t> now_ns;      // the global simulated time
  std::atomic<std::uint32_t> generation;  // futex: +1 at every time step (participants wait)
  std::atomic<std::uint32_t> published;   // futex: +1 at every slot change (the master waits)
  std::atomic<std::uint32_t> released;    // 1: time runs on the wall clock from release_at
  std::atomic<std::uint32_t> reserved;
  std::atomic<std::uint64_t> released_mono_ns;  // CLOCK_MONOTONIC at release
  LockstepSlot slots[kLockstepMaxSlots];
};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free);
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);
static_assert(sizeof(std::atomic<std::uint32_t>) == 4, "futex words are 32 bits");

// "FILE:SLOT" (the --lockstep option of vigil-cam, vigil-gateway, vigil-robot-sim). The slot is
// after the last ':' and must be 0..kLockstepMaxSlots-1. nullopt and `error` naming the text
// and the reason otherwise.
struct LockstepSpec {
  std::string path;
  int slot = 0;
};
std::optional<LockstepSpec> parse_lockstep_spec(std::string_view text, std::string& error);

// A participant's clock.
class LockstepClock final : public hal::Clock {
 public:
  // Maps the file and registers in `slot` (free or pending). nullptr and `error` ("PATH:
  // lockstep: reason") when the file is missing, not a lockstep file of this version, the slot
  // is out of range or already taken by a running participant. Start-up.
  static std::unique_ptr<LockstepClock> open(const std::string& path, int slot, std::string& error);
  ~LockstepClock() override;  // leave()s and unmaps
  LockstepClock(const LockstepClock&) = delete;
  LockstepClock& operator=(const LockstepClock&) = delete;

  // The global simulated time (after release: plus the wall-clock time since). O(1), no heap.
  std::uint64_t now_ns() const override;
  // Publishes "asleep until t_ns" and blocks until the global time reaches it (at once when it
  // has). Signals do not end the wait (the caller's handler runs; the wait resumes). No heap;
  // one futex wake per call, a futex wait per time step it sleeps through.
  void sleep_until(std::uint64_t t_ns) override;
  // Marks the slot exited: time no longer waits for this participant. Idempotent.
  void leave();
  int slot() const { return slot_; }

 private:
  LockstepClock(int fd, LockstepLayout* map, int slot) : fd_(fd), map_(map), slot_(slot) {}
  int fd_;
  LockstepLayout* map_;
  int slot_;
  bool left_ = false;
};

// The time master (one per run: the runner). Not thread-safe (one master thread); participants
// may be threads or processes.
class LockstepMaster {
 public:
  // Creates (truncates) the file with `slots` free slots (1..kLockstepMaxSlots) and the global
  // time at start_ns. nullptr and `error` naming the path on failure. Start-up.
  static std::unique_ptr<LockstepMaster> create(const std::string& path, int slots,
                                                std::uint64_t start_ns, std::string& error);
  ~LockstepMaster();  // releases the participants (release()) and unmaps
  LockstepMaster(const LockstepMaster&) = delete;
  LockstepMaster& operator=(const LockstepMaster&) = delete;

  int slots() const { return slots_; }
  std::uint64_t now_ns() const;
  SlotState state(int slot) const;
  // Marks a free slot pending: time waits until a participant registers in it and sleeps.
  // Throws std::out_of_range for a slot outside 0..slots()-1.
  void expect(int slot);
  // The participant of `slot` is gone (it died): the slot is ignored from now on. Throws
  // std::out_of_range like expect().
  void free_slot(int slot);
  // Paused: the slot counts as asleep forever and its wake time is not a candidate (a
  // SIGSTOPped process). Unpaused: counted again (running if its wake time has passed).
  void set_paused(int slot, bool paused);
  bool paused(int slot) const;

  // True when every pending or active, unpaused slot is asleep (wake time > now). O(slots).
  bool all_asleep() const;
  // Waits (futex, wall clock) until all_asleep() or timeout_ns passed; returns all_asleep().
  bool wait_all_asleep(std::uint64_t timeout_ns) const;
  // The smallest wake time of the active, unpaused slots; nullopt when there is none.
  std::optional<std::uint64_t> next_wake() const;
  // Moves the global time to t_ns (ignored when t_ns <= now) and wakes the sleepers. Call only
  // when all_asleep(): the caller has delivered what the participants sent. O(1).
  void advance_to(std::uint64_t t_ns);
  // Lets time run on the wall clock from now: no participant blocks any more. Idempotent.
  void release();

 private:
  LockstepMaster(int fd, LockstepLayout* map, int slots) : fd_(fd), map_(map), slots_(slots) {}
  void check(int slot, const char* what) const;
  int fd_;
  LockstepLayout* map_;
  int slots_;
  std::uint64_t paused_ = 0;  // bit per slot
};

}  // namespace vigil::posix
