#pragma once
// An in-memory DatagramLink for the firmware tests: what the camera sends is kept (a vector
// reserved up front), what the test queues is received. Not for allocation tests.
#include <cstring>
#include <deque>
#include <vector>

#include "hal/api/datagram_link.hpp"

namespace vigil::firmware::test {

class FakeLink : public hal::DatagramLink {
 public:
  explicit FakeLink(std::size_t max_datagram = 1472) : max_(max_datagram) {}
  hal::LinkResult send(std::span<const std::byte> d) override {
    if (refuse) {
      ++stats_.send_dropped;
      return {hal::LinkStatus::kRefused, 0};
    }
    if (d.size() > max_) return {hal::LinkStatus::kTooLarge, 0};
    sent.emplace_back(d.begin(), d.end());
    ++stats_.sent;
    return {hal::LinkStatus::kOk, d.size()};
  }
  hal::LinkResult receive(std::span<std::byte> buffer) override {
    if (inbox.empty()) return {hal::LinkStatus::kWouldBlock, 0};
    const auto d = inbox.front();
    inbox.pop_front();
    if (d.size() > buffer.size()) return {hal::LinkStatus::kTooLarge, 0};
    if (!d.empty()) std::memcpy(buffer.data(), d.data(), d.size());
    ++stats_.received;
    return {hal::LinkStatus::kOk, d.size()};
  }
  std::size_t max_datagram() const override { return max_; }
  const hal::LinkStats& stats() const override { return stats_; }
  std::string_view last_error() const override { return {}; }

  std::vector<std::vector<std::byte>> sent;
  std::deque<std::vector<std::byte>> inbox;
  bool refuse = false;

 private:
  std::size_t max_;
  hal::LinkStats stats_;
};

}  // namespace vigil::firmware::test
