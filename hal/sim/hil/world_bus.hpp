#pragma once
// The HIL world bus: a small shared-memory file (mmap, fixed layout) through which the processes
// of a hardware-in-the-loop run share the simulated world's physics. The runner (vigil-hil)
// creates it and sets the scenario's time origin; vigil-robot-sim writes the robot's true joint
// state every cycle; every vigil-cam's sim backend reads it at capture, so the rendered robot
// moves as the controller moves it. It is the simulator's physics, not a product interface: it
// never appears on the wire or in shared/.
//
// Start-up: the runner creates the bus without an origin and starts the processes; each camera
// learns its background, counts itself ready and waits for the origin, which the runner sets a
// moment ahead once all are ready, so scenario time 0 finds every process running however slow
// the machine (or the build) is.
//
// The bus keeps the newest robot state and the one before it, so a reader can take the newest
// state measured strictly before a time (read_robot_before): in a lockstep run a camera that
// captures at the instant the robot simulator steps must not depend on which of the two ran
// first (hal/posix/lockstep_clock.hpp).
//
// Concurrency: one writer of the robot state (a seqlock: readers retry while a write is in
// progress, they never block the writer); the origin is written once, by the runner.
// Every field is a lock-free std::atomic, so readers and writers in different processes are
// well-defined. No heap after open/create; every call is O(joints).
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace vigil::hil {

inline constexpr std::uint64_t kWorldBusMagic = 0x5355424c44525756ull;  // "VWRLDBUS"
inline constexpr std::uint32_t kWorldBusVersion = 2;
inline constexpr std::size_t kWorldBusJoints = 8;

// The file's layout (shared between processes of one build; the magic and version guard it).
struct WorldBusLayout {
  std::atomic<std::uint64_t> magic;
  std::atomic<std::uint32_t> version;
  std::atomic<std::uint32_t> dof;
  // CLOCK_MONOTONIC time of scenario time 0 (all processes of a run share the machine's clock);
  // 0 until the runner has seen every process ready.
  std::atomic<std::uint64_t> origin_ns;
  std::atomic<std::uint32_t> ready;  // processes that finished start-up (cameras: learned)
  std::atomic<std::uint32_t> reserved;
  // Robot state, seqlock-protected: odd while being written.
  std::atomic<std::uint32_t> robot_seq;
  std::atomic<std::uint32_t> robot_valid;   // 0 until vigil-robot-sim has written once
  std::atomic<std::uint64_t> robot_t_ns;    // CLOCK_MONOTONIC of the state
  std::atomic<std::uint64_t> robot_cycles;  // written states so far
  std::array<std::atomic<std::uint64_t>, kWorldBusJoints> q_bits;  // doubles, bit-cast
  // The state before (valid once two states were written).
  std::atomic<std::uint64_t> prev_t_ns;
  std::array<std::atomic<std::uint64_t>, kWorldBusJoints> prev_q_bits;
};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free);
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);

struct RobotSample {
  std::uint64_t t_ns = 0;
  std::uint64_t cycles = 0;
  int dof = 0;
  std::array<double, kWorldBusJoints> q{};
};

class WorldBus {
 public:
  // Creates (truncates) the file with the given robot joint count and origin (0: set later with
  // set_origin). nullptr and
  // `error` naming the path on failure (or dof out of 1..kWorldBusJoints). Start-up.
  static std::unique_ptr<WorldBus> create(const std::string& path, int dof, std::uint64_t origin_ns,
                                          std::string& error);
  // Maps an existing bus. nullptr and `error` (path: reason) when it is missing, too small or
  // not a bus of this version. Start-up.
  static std::unique_ptr<WorldBus> open(const std::string& path, std::string& error);
  ~WorldBus();
  WorldBus(const WorldBus&) = delete;
  WorldBus& operator=(const WorldBus&) = delete;

  std::uint64_t origin_ns() const { return bus_->origin_ns.load(std::memory_order_acquire); }
  void set_origin(std::uint64_t t_ns) { bus_->origin_ns.store(t_ns, std::memory_order_release); }
  // The origin once the runner has set it: polls every millisecond while `keep_waiting()` is
  // true. 0 when it gave up. Start-up only.
  template <class F>
  std::uint64_t wait_for_origin(F keep_waiting) const;
  void mark_ready() { bus_->ready.fetch_add(1, std::memory_order_acq_rel); }
  std::uint32_t ready_count() const { return bus_->ready.load(std::memory_order_acquire); }
  int dof() const { return static_cast<int>(bus_->dof.load(std::memory_order_relaxed)); }

  // The robot's true state at t_ns (CLOCK_MONOTONIC). q.size() must equal dof() (else false,
  // nothing written). Single writer. O(dof), no heap.
  bool write_robot(std::uint64_t t_ns, std::span<const double> q);
  // The newest consistent robot state; false before the first write_robot. Retries while a
  // write is in progress (bounded: a writer killed mid-write leaves the last good state
  // unreadable, then false). O(dof), no heap.
  bool read_robot(RobotSample& out) const;
  // The newest consistent robot state measured strictly before t_ns (the newest or the one
  // before it); false when neither is (or before the first write). Retries as read_robot.
  // O(dof), no heap.
  bool read_robot_before(std::uint64_t t_ns, RobotSample& out) const;

 private:
  WorldBus(int fd, WorldBusLayout* bus) : fd_(fd), bus_(bus) {}
  static void sleep_ms(int ms);
  bool read(std::uint64_t before_ns, RobotSample& out) const;
  int fd_;
  WorldBusLayout* bus_;
};

template <class F>
std::uint64_t WorldBus::wait_for_origin(F keep_waiting) const {
  for (;;) {
    if (const std::uint64_t o = origin_ns(); o != 0) return o;
    if (!keep_waiting()) return 0;
    sleep_ms(1);
  }
}

}  // namespace vigil::hil
