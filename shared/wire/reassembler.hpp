#pragma once
// Reassembly of one source's fragmented messages into a caller-owned buffer (PROTOCOL.md 4.3).
// One message is reassembled at a time: a fragment of a newer message drops an incomplete one
// (reported, so the loss is counted); fragments may arrive in any order within a message; a
// fragment received twice is reported as a duplicate and not copied again. No clock inside: the
// caller passes now_ns. No heap; every call is O(fragment length) except the start of a new
// message, which clears count / 64 words of the fragment bitmap.
#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/wire/fragment.hpp"

namespace vigil::wire {

class Reassembler {
 public:
  enum class Outcome : std::uint8_t {
    kPending,       // stored; the message is not complete yet
    kComplete,      // this fragment completed the message: message() holds it
    kDuplicate,     // this fragment (or the completed message) was already received
    kStale,         // fragment of a message older than the one being reassembled
    kTooLarge,      // message longer than the buffer, or more fragments than the bitmap holds
    kInconsistent,  // disagrees with earlier fragments of the same message
  };
  struct AddResult {
    Outcome outcome = Outcome::kPending;
    bool dropped_incomplete = false;  // an incomplete older message was dropped to start this one
  };

  // buffer: the largest message accepted; received_bits: 1 bit per fragment (max fragments =
  // 64 * received_bits.size(), at most 65535). Both must outlive the Reassembler.
  Reassembler(std::span<std::byte> buffer, std::span<std::uint64_t> received_bits)
      : buffer_(buffer), bits_(received_bits) {}

  // Adds a fragment that parse_fragment() accepted (data = its slice). The completed message
  // stays available through message() until the next add() that starts another message.
  AddResult add(const FragmentHeader& h, std::span<const std::byte> data, std::uint64_t now_ns);

  // Drops an incomplete message whose first fragment arrived more than timeout_ns before now_ns;
  // returns true when it did.
  bool expire(std::uint64_t now_ns, std::uint64_t timeout_ns);

  bool pending() const { return state_ == State::kPending; }
  std::span<const std::byte> message() const;  // empty unless the last message is complete

  std::size_t capacity() const { return buffer_.size(); }
  std::size_t max_fragments() const;

 private:
  enum class State : std::uint8_t { kIdle, kPending, kComplete };
  bool has(std::size_t i) const { return ((bits_[i / 64] >> (i % 64)) & 1u) != 0; }
  void start(const FragmentHeader& h, std::uint64_t now_ns);

  std::span<std::byte> buffer_;
  std::span<std::uint64_t> bits_;
  State state_ = State::kIdle;
  FragmentHeader current_{};
  std::size_t received_ = 0;
  std::uint64_t started_ns_ = 0;
};

}  // namespace vigil::wire
