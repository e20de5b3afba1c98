#pragma once
// An in-memory DatagramLink pair for firmware and gateway tests (and later HIL tests): what
// LoopbackPair::a() sends, b() receives and vice versa, with the semantics of a connected UDP
// socket — message boundaries kept, no delivery guarantee, datagrams beyond max_datagram
// refused, a too-small receive buffer truncates (kTooLarge). Each direction is a bounded queue
// of `queue_depth` datagrams preallocated at construction; a send into a full queue is dropped
// and reported as kWouldBlock (as a full socket buffer would be), and counted.
//
// Fault injection: a LinkFaultInjector set on a link decides, per datagram that link sends,
// whether it is delivered, dropped, corrupted (one bit flipped), duplicated or reordered
// (delivered after the next one): the faults of IEC 61784-3 that the black channel
// (shared/wire) must detect. The sender still sees kOk for a datagram a fault removes, exactly
// as with a real network. set_listening(false) on a link makes its peer's sends return
// kRefused (the peer port is closed: standalone operation).
//
// send/receive are O(datagram size), never allocate, and take one mutex shared by the pair, so
// the two ends may be used from different threads (stats() and fault_stats() are plain reads:
// look at them when the other thread is quiet).
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "hal/api/datagram_link.hpp"

namespace vigil::hal {

enum class LinkFault : std::uint8_t {
  kNone,       // deliver
  kDrop,       // lose it
  kCorrupt,    // deliver with the lowest bit of byte size/2 inverted (empty datagram: as is)
  kDuplicate,  // deliver twice
  kReorder,    // hold it back; deliver it right after the next datagram of this direction
               // (a second kReorder while one is held releases the first before holding)
};

// Decides the fate of each datagram a link sends. Called with the pair's mutex held, once per
// datagram that passed the size and listening checks; `index` counts those datagrams from 0
// per sending link. Must not call back into the links.
class LinkFaultInjector {
 public:
  virtual ~LinkFaultInjector() = default;
  virtual LinkFault on_send(std::uint64_t index, std::span<const std::byte> datagram) = 0;
};

// A fixed schedule: datagram index -> fault, given at construction (start-up); every other
// datagram is delivered. on_send is O(log n) and allocates nothing.
class LinkFaultSchedule final : public LinkFaultInjector {
 public:
  explicit LinkFaultSchedule(std::vector<std::pair<std::uint64_t, LinkFault>> plan);
  LinkFault on_send(std::uint64_t index, std::span<const std::byte> datagram) override;

 private:
  std::vector<std::pair<std::uint64_t, LinkFault>> plan_;  // sorted by index
};

// What the faults did to the datagrams one link sent.
struct LinkFaultStats {
  std::uint64_t dropped = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
};

class LoopbackPair;

class LoopbackLink final : public DatagramLink {
 public:
  LoopbackLink(const LoopbackLink&) = delete;
  LoopbackLink& operator=(const LoopbackLink&) = delete;

  // kOk, kTooLarge (> max_datagram), kWouldBlock (the peer's queue is full: dropped),
  // kRefused (the peer is not listening). Everything but kOk counts in send_dropped.
  LinkResult send(std::span<const std::byte> datagram) override;
  // kOk, kWouldBlock (nothing waiting), kTooLarge (truncated to the buffer, consumed, counted).
  LinkResult receive(std::span<std::byte> buffer) override;
  std::size_t max_datagram() const override;
  const LinkStats& stats() const override { return stats_; }
  std::string_view last_error() const override { return last_error_; }

  // Faults for the datagrams this link sends (nullptr: none). The injector must outlive its
  // use. A datagram held back for reordering is released by the next send or by flush().
  void set_faults(LinkFaultInjector* faults);
  void flush();  // delivers a datagram held back for reordering now, if any
  const LinkFaultStats& fault_stats() const { return fault_stats_; }
  // Whether this end accepts datagrams; false makes the peer's sends return kRefused.
  void set_listening(bool listening);
  std::size_t pending() const;  // datagrams waiting to be received here
  // Datagrams the peer sent that this link's full inbox could not take (the peer saw
  // kWouldBlock and counted them in its send_dropped): the loss, counted where it happens.
  std::uint64_t queue_overflows() const { return queue_overflows_; }

 private:
  friend class LoopbackPair;
  struct Queue {
    std::vector<std::byte> data;  // depth * max_datagram bytes
    std::vector<std::size_t> sizes;
    std::size_t head = 0;
    std::size_t count = 0;
  };
  LoopbackLink(LoopbackPair& pair, std::size_t max_datagram, std::size_t depth);
  // Into this link's inbox (optionally with one bit inverted); false when full (counted).
  bool push(std::span<const std::byte> datagram, bool corrupt);
  void release_held();  // pushes the held-back datagram to the peer; mutex held

  LoopbackPair& pair_;
  LoopbackLink* peer_ = nullptr;
  std::size_t max_datagram_;
  Queue inbox_;
  std::vector<std::byte> held_;  // a datagram held back for reordering
  std::size_t held_size_ = 0;
  bool holding_ = false;
  bool listening_ = true;
  LinkFaultInjector* faults_ = nullptr;
  std::uint64_t fault_index_ = 0;
  LinkStats stats_;
  LinkFaultStats fault_stats_;
  std::uint64_t queue_overflows_ = 0;
  std::string_view last_error_;  // points at string literals only
};

class LoopbackPair {
 public:
  // max_datagram: the largest datagram either end accepts (> 0); queue_depth: datagrams each
  // direction holds (> 0). Allocates both queues now (2 * queue_depth * max_datagram bytes);
  // throws std::invalid_argument on a zero argument. Not movable (the links refer to it).
  LoopbackPair(std::size_t max_datagram, std::size_t queue_depth);
  LoopbackPair(const LoopbackPair&) = delete;
  LoopbackPair& operator=(const LoopbackPair&) = delete;

  LoopbackLink& a() { return a_; }
  LoopbackLink& b() { return b_; }

 private:
  friend class LoopbackLink;
  std::mutex mutex_;
  LoopbackLink a_;
  LoopbackLink b_;
};

}  // namespace vigil::hal
