#include "shared/wire/reassembler.hpp"

#include <algorithm>
#include <cstring>

#include "shared/wire/sequence.hpp"

namespace vigil::wire {

std::size_t Reassembler::max_fragments() const {
  return std::min<std::size_t>(64 * bits_.size(), kMaxFragments);
}

void Reassembler::start(const FragmentHeader& h, std::uint64_t now_ns) {
  std::fill_n(bits_.begin(), (std::size_t{h.count} + 63) / 64, std::uint64_t{0});
  current_ = h;
  received_ = 0;
  started_ns_ = now_ns;
  state_ = State::kPending;
}

Reassembler::AddResult Reassembler::add(const FragmentHeader& h, std::span<const std::byte> data,
                                        std::uint64_t now_ns) {
  // Geometry again (parse_fragment checked it): the copy below must stay inside the buffer even
  // for a caller that skipped parse_fragment.
  if (h.count == 0 || h.index >= h.count || h.stride == 0 ||
      (std::size_t{h.message_length} + h.stride - 1) / h.stride != h.count ||
      data.size() != h.data_length()) {
    return {Outcome::kInconsistent, false};
  }
  if (h.message_length > buffer_.size() || h.count > max_fragments()) {
    return {Outcome::kTooLarge, false};
  }
  bool dropped = false;
  const bool same_session = state_ != State::kIdle && h.session == current_.session;
  if (same_session && h.sequence == current_.sequence) {
    if (state_ == State::kComplete) return {Outcome::kDuplicate, false};
    if (h.message_length != current_.message_length || h.count != current_.count ||
        h.stride != current_.stride) {
      return {Outcome::kInconsistent, false};
    }
  } else {
    if (same_session && sequence_newer(current_.sequence, h.sequence)) {
      return {Outcome::kStale, false};
    }
    dropped = state_ == State::kPending;
    start(h, now_ns);
  }
  if (has(h.index)) return {Outcome::kDuplicate, dropped};
  if (!data.empty()) std::memcpy(buffer_.data() + h.offset(), data.data(), data.size());
  bits_[h.index / 64] |= std::uint64_t{1} << (h.index % 64);
  if (++received_ == current_.count) {
    state_ = State::kComplete;
    return {Outcome::kComplete, dropped};
  }
  return {Outcome::kPending, dropped};
}

bool Reassembler::expire(std::uint64_t now_ns, std::uint64_t timeout_ns) {
  if (state_ != State::kPending || now_ns < started_ns_ || now_ns - started_ns_ <= timeout_ns) {
    return false;
  }
  state_ = State::kIdle;
  return true;
}

std::span<const std::byte> Reassembler::message() const {
  if (state_ != State::kComplete) return {};
  return std::span<const std::byte>(buffer_).first(current_.message_length);
}

}  // namespace vigil::wire
