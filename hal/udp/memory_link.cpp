// In-memory loopback links: two preallocated ring queues of fixed-size slots, one per direction.
#include "hal/udp/memory_link.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace vigil::hal {

LinkFaultSchedule::LinkFaultSchedule(std::vector<std::pair<std::uint64_t, LinkFault>> plan)
    : plan_(std::move(plan)) {
  std::stable_sort(plan_.begin(), plan_.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
}

LinkFault LinkFaultSchedule::on_send(std::uint64_t index, std::span<const std::byte>) {
  const auto it = std::lower_bound(plan_.begin(), plan_.end(), index,
                                   [](const auto& e, std::uint64_t i) { return e.first < i; });
  return it != plan_.end() && it->first == index ? it->second : LinkFault::kNone;
}

LoopbackLink::LoopbackLink(LoopbackPair& pair, std::size_t max_datagram, std::size_t depth)
    : pair_(pair), max_datagram_(max_datagram) {
  if (max_datagram == 0 || depth == 0) {
    throw std::invalid_argument("LoopbackPair: max_datagram and queue_depth must be > 0");
  }
  inbox_.data.resize(max_datagram * depth);
  inbox_.sizes.resize(depth);
  held_.resize(max_datagram);
}

std::size_t LoopbackLink::max_datagram() const {
  return max_datagram_;
}

bool LoopbackLink::push(std::span<const std::byte> datagram, bool corrupt) {
  const std::size_t depth = inbox_.sizes.size();
  if (inbox_.count == depth) {
    ++queue_overflows_;
    return false;
  }
  const std::size_t slot = (inbox_.head + inbox_.count) % depth;
  std::byte* dst = inbox_.data.data() + slot * max_datagram_;
  if (!datagram.empty()) std::memcpy(dst, datagram.data(), datagram.size());
  if (corrupt && !datagram.empty()) dst[datagram.size() / 2] ^= std::byte{1};
  inbox_.sizes[slot] = datagram.size();
  ++inbox_.count;
  return true;
}

void LoopbackLink::release_held() {
  if (!holding_) return;
  holding_ = false;
  peer_->push(std::span<const std::byte>(held_.data(), held_size_), false);  // loss counted there
}

LinkResult LoopbackLink::send(std::span<const std::byte> datagram) {
  const std::lock_guard<std::mutex> lock(pair_.mutex_);
  if (datagram.size() > max_datagram_) {
    ++stats_.send_dropped;
    last_error_ = "loopback send: datagram larger than max_datagram";
    return {LinkStatus::kTooLarge, 0};
  }
  if (!peer_->listening_) {
    ++stats_.send_dropped;
    last_error_ = "loopback send: peer not listening";
    return {LinkStatus::kRefused, 0};
  }
  const LinkFault fault =
      faults_ != nullptr ? faults_->on_send(fault_index_, datagram) : LinkFault::kNone;
  ++fault_index_;
  bool queued = true;  // false: the peer's queue was full (the sender is told)
  switch (fault) {
    case LinkFault::kNone:
      queued = peer_->push(datagram, false);
      break;
    case LinkFault::kDrop:
      ++fault_stats_.dropped;
      break;
    case LinkFault::kCorrupt:
      ++fault_stats_.corrupted;
      queued = peer_->push(datagram, true);
      break;
    case LinkFault::kDuplicate:
      ++fault_stats_.duplicated;
      queued = peer_->push(datagram, false);
      if (queued) peer_->push(datagram, false);  // a full queue loses the copy (counted there)
      break;
    case LinkFault::kReorder:
      ++fault_stats_.reordered;
      release_held();
      std::copy(datagram.begin(), datagram.end(), held_.begin());
      held_size_ = datagram.size();
      holding_ = true;
      break;
  }
  if (fault != LinkFault::kReorder) release_held();  // after this datagram: reordered
  if (!queued) {
    ++stats_.send_dropped;
    last_error_ = "loopback send: peer queue full";
    return {LinkStatus::kWouldBlock, 0};
  }
  ++stats_.sent;
  return {LinkStatus::kOk, datagram.size()};
}

LinkResult LoopbackLink::receive(std::span<std::byte> buffer) {
  const std::lock_guard<std::mutex> lock(pair_.mutex_);
  if (inbox_.count == 0) return {LinkStatus::kWouldBlock, 0};
  const std::size_t depth = inbox_.sizes.size();
  const std::size_t size = inbox_.sizes[inbox_.head];
  const std::size_t n = std::min(size, buffer.size());
  if (n > 0) std::memcpy(buffer.data(), inbox_.data.data() + inbox_.head * max_datagram_, n);
  inbox_.head = (inbox_.head + 1) % depth;
  --inbox_.count;
  if (size > buffer.size()) {
    ++stats_.receive_errors;
    last_error_ = "loopback receive: datagram truncated (buffer too small)";
    return {LinkStatus::kTooLarge, n};
  }
  ++stats_.received;
  return {LinkStatus::kOk, n};
}

void LoopbackLink::set_faults(LinkFaultInjector* faults) {
  const std::lock_guard<std::mutex> lock(pair_.mutex_);
  faults_ = faults;
}

void LoopbackLink::flush() {
  const std::lock_guard<std::mutex> lock(pair_.mutex_);
  release_held();
}

void LoopbackLink::set_listening(bool listening) {
  const std::lock_guard<std::mutex> lock(pair_.mutex_);
  listening_ = listening;
}

std::size_t LoopbackLink::pending() const {
  const std::lock_guard<std::mutex> lock(pair_.mutex_);
  return inbox_.count;
}

LoopbackPair::LoopbackPair(std::size_t max_datagram, std::size_t queue_depth)
    : a_(*this, max_datagram, queue_depth), b_(*this, max_datagram, queue_depth) {
  a_.peer_ = &b_;
  b_.peer_ = &a_;
}

}  // namespace vigil::hal
