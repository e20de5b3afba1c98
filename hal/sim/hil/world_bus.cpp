// The HIL world bus (see world_bus.hpp): creation, mapping and the seqlock.
#include "hal/sim/hil/world_bus.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cstring>
#include <new>

namespace vigil::hil {
namespace {

WorldBusLayout* map_file(int fd) {
  void* p = mmap(nullptr, sizeof(WorldBusLayout), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  return p == MAP_FAILED ? nullptr : static_cast<WorldBusLayout*>(p);
}

}  // namespace

std::unique_ptr<WorldBus> WorldBus::create(const std::string& path, int dof,
                                           std::uint64_t origin_ns, std::string& error) {
  if (dof < 1 || dof > static_cast<int>(kWorldBusJoints)) {
    error = path + ": world bus: " + std::to_string(dof) + " joints, at most " +
            std::to_string(kWorldBusJoints);
    return nullptr;
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0 || ftruncate(fd, sizeof(WorldBusLayout)) != 0) {
    error = path + ": world bus: " + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return nullptr;
  }
  WorldBusLayout* bus = map_file(fd);
  if (bus == nullptr) {
    error = path + ": world bus: mmap: " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  }
  // The zero-filled file is a valid object representation of the atomics (all lock-free).
  bus = new (bus) WorldBusLayout{};
  bus->dof.store(static_cast<std::uint32_t>(dof));
  bus->origin_ns.store(origin_ns);
  bus->version.store(kWorldBusVersion);
  bus->magic.store(kWorldBusMagic, std::memory_order_release);
  return std::unique_ptr<WorldBus>(new WorldBus(fd, bus));
}

std::unique_ptr<WorldBus> WorldBus::open(const std::string& path, std::string& error) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  struct stat st {};
  if (fd < 0 || fstat(fd, &st) != 0) {
    error = path + ": world bus: " + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return nullptr;
  }
  if (static_cast<std::size_t>(st.st_size) < sizeof(WorldBusLayout)) {
    error = path + ": world bus: file too small (" + std::to_string(st.st_size) + " bytes)";
    ::close(fd);
    return nullptr;
  }
  WorldBusLayout* bus = map_file(fd);
  if (bus == nullptr) {
    error = path + ": world bus: mmap: " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  }
  if (bus->magic.load(std::memory_order_acquire) != kWorldBusMagic ||
      bus->version.load() != kWorldBusVersion) {
    error = path + ": not a world bus of version " + std::to_string(kWorldBusVersion);
    munmap(bus, sizeof(WorldBusLayout));
    ::close(fd);
    return nullptr;
  }
  return std::unique_ptr<WorldBus>(new WorldBus(fd, bus));
}

void WorldBus::sleep_ms(int ms) {
  timespec t{0, static_cast<long>(ms) * 1'000'000L};
  nanosleep(&t, nullptr);
}

WorldBus::~WorldBus() {
  munmap(bus_, sizeof(WorldBusLayout));
  ::close(fd_);
}

bool WorldBus::write_robot(std::uint64_t t_ns, std::span<const double> q) {
  if (q.size() != static_cast<std::size_t>(dof())) return false;
  const std::uint32_t s = bus_->robot_seq.load(std::memory_order_relaxed);
  bus_->robot_seq.store(s + 1, std::memory_order_relaxed);  // odd: writing
  std::atomic_thread_fence(std::memory_order_release);
  if (bus_->robot_valid.load(std::memory_order_relaxed) != 0) {
    bus_->prev_t_ns.store(bus_->robot_t_ns.load(std::memory_order_relaxed),
                          std::memory_order_relaxed);
    for (std::size_t i = 0; i < q.size(); ++i) {
      bus_->prev_q_bits[i].store(bus_->q_bits[i].load(std::memory_order_relaxed),
                                 std::memory_order_relaxed);
    }
  }
  bus_->robot_t_ns.store(t_ns, std::memory_order_relaxed);
  bus_->robot_cycles.store(bus_->robot_cycles.load(std::memory_order_relaxed) + 1,
                           std::memory_order_relaxed);
  for (std::size_t i = 0; i < q.size(); ++i) {
    bus_->q_bits[i].store(std::bit_cast<std::uint64_t>(q[i]), std::memory_order_relaxed);
  }
  bus_->robot_valid.store(1, std::memory_order_relaxed);
  bus_->robot_seq.store(s + 2, std::memory_order_release);  // even: consistent
  return true;
}

bool WorldBus::read_robot(RobotSample& out) const {
  return read(~std::uint64_t{0}, out);
}

bool WorldBus::read_robot_before(std::uint64_t t_ns, RobotSample& out) const {
  return read(t_ns, out);
}

bool WorldBus::read(std::uint64_t before_ns, RobotSample& out) const {
  for (int attempt = 0; attempt < 10000; ++attempt) {
    const std::uint32_t s1 = bus_->robot_seq.load(std::memory_order_acquire);
    if ((s1 & 1u) != 0) continue;
    if (bus_->robot_valid.load(std::memory_order_relaxed) == 0) return false;
    RobotSample r;
    r.dof = dof();
    r.t_ns = bus_->robot_t_ns.load(std::memory_order_relaxed);
    r.cycles = bus_->robot_cycles.load(std::memory_order_relaxed);
    // Newest, or (when it is not before before_ns) the one before it; cycles counts written
    // states, so the previous one is cycles - 1 and exists from cycles == 2 on.
    const bool prev = before_ns != ~std::uint64_t{0} && !(r.t_ns < before_ns);
    if (prev) {
      r.t_ns = bus_->prev_t_ns.load(std::memory_order_relaxed);
      r.cycles -= 1;
    }
    const auto& q = prev ? bus_->prev_q_bits : bus_->q_bits;
    for (std::size_t i = 0; i < static_cast<std::size_t>(r.dof); ++i) {
      r.q[i] = std::bit_cast<double>(q[i].load(std::memory_order_relaxed));
    }
    std::atomic_thread_fence(std::memory_order_acquire);
    if (bus_->robot_seq.load(std::memory_order_relaxed) == s1) {
      if (prev && (r.cycles == 0 || !(r.t_ns < before_ns))) return false;
      out = r;
      return true;
    }
  }
  return false;
}

}  // namespace vigil::hil
