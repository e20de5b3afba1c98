#pragma once
// End-to-end protection of the controller link (CONTROLLER_LINK.md section 3), in the manner of
// AUTOSAR E2E profile 1: byte 0 of every protected frame is a CRC-8/SAE-J1850 over the
// message's 16-bit data id (not transmitted) and data bytes 1..dlc-1; the low nibble of byte 1
// is an alive counter 0..15 that the sender steps by one per frame of that message.
//
// E2EChecker is the receiving end for one message: it detects and counts IEC 61784-3's faults
// — corruption (CRC), masquerade (a frame with the right CAN id from another source: its data
// id differs, so its CRC does not match ours; when it matches a known foreign data id it is
// counted as masquerade, otherwise as corruption), repetition, loss, wrong order (alive
// counter), delay and loss of the link (receive timeout). Insertion (a CAN id nobody expects)
// is counted one level up, by the receivers in receivers.hpp. No heap, no clock inside (now_ns
// is passed in). Not thread-safe: one thread owns a checker.
#include <cstdint>
#include <span>
#include <string_view>

#include "shared/controller/can_frame.hpp"

namespace vigil::ctl {

inline constexpr std::uint8_t kCounterModulo = 16;

// The data id of a message on a link: link id (configured alike on both ends; separates cells
// sharing a bus) in the high byte, the message's code (vigil.dbc attribute VigilE2EDataId) in
// the low byte.
constexpr std::uint16_t make_data_id(std::uint8_t link_id, std::uint8_t message_code) {
  return static_cast<std::uint16_t>((link_id << 8) | message_code);
}

// CRC-8 over data_id low byte, data_id high byte, then f.data[1 .. f.dlc-1]. O(dlc).
std::uint8_t e2e_crc(const CanFrame& f, std::uint16_t data_id);
// Writes the counter into the low nibble of data[1] (the high nibble is kept) and the CRC into
// data[0]. Requires f.dlc >= 2.
void e2e_protect(CanFrame& f, std::uint16_t data_id, std::uint8_t counter);
constexpr std::uint8_t e2e_counter(const CanFrame& f) {
  return static_cast<std::uint8_t>(f.data[1] & 0x0Fu);
}

// The sending end for one message: protect() fills CRC and counter and steps the counter.
class E2ESender {
 public:
  explicit E2ESender(std::uint16_t data_id, std::uint8_t first_counter = 0)
      : data_id_(data_id), counter_(static_cast<std::uint8_t>(first_counter % kCounterModulo)) {}
  void protect(CanFrame& f);
  std::uint8_t next_counter() const { return counter_; }
  std::uint16_t data_id() const { return data_id_; }

 private:
  std::uint16_t data_id_;
  std::uint8_t counter_;
};

enum class E2EFault : std::uint8_t {
  kNone = 0,
  kLength,        // wrong DLC, remote or extended frame under this message's id (malformed)
  kCorrupted,     // CRC mismatch (corruption, or a source whose data id we do not know)
  kMasquerade,    // CRC matches a known foreign data id: a frame from the wrong source
  kRepetition,    // same alive counter as the last accepted frame
  kWrongOrder,    // counter behind the last accepted one (8..15 steps ahead mod 16)
  kLoss,          // counter jumped by more than max_delta: too many frames lost
  kInvalidValue,  // CRC and counter fine but the content is out of range (sender fault)
  kInsertion,     // a CAN id this receiver does not expect (receivers.hpp)
  kTimeout,       // no acceptable frame for longer than the timeout (delay, loss of link)
};
std::string_view to_string(E2EFault f);

struct E2EConfig {
  std::uint16_t data_id = 0;
  std::uint8_t dlc = 8;
  // Counter steps accepted: 1..max_delta (so up to max_delta - 1 lost frames in a row are
  // tolerated, and counted). 1..7; larger steps up to 7 are kLoss, 8..15 kWrongOrder.
  std::uint8_t max_delta = 3;
  // Receive timeout; 0 disables it (event messages).
  std::uint64_t timeout_ns = 0;
  // Data ids of other sources known on the bus (other cells' links, other messages): a frame
  // whose CRC matches one of them is counted as a masquerade. Must outlive the checker.
  std::span<const std::uint16_t> foreign_data_ids{};
};

// Every frame given to check() counts exactly once: as accepted or under one fault.
struct E2EStats {
  std::uint64_t frames = 0;
  std::uint64_t accepted = 0;
  std::uint64_t length_errors = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t masquerades = 0;
  std::uint64_t repetitions = 0;
  std::uint64_t wrong_order = 0;
  std::uint64_t loss_jumps = 0;
  std::uint64_t invalid_values = 0;
  // Events, not frame verdicts.
  std::uint64_t lost_frames = 0;  // counter gaps before accepted frames and jumps, summed
  std::uint64_t timeouts = 0;     // receive-timeout episodes entered

  std::uint64_t rejected() const {
    return length_errors + corrupted + masquerades + repetitions + wrong_order + loss_jumps +
           invalid_values;
  }
  std::uint64_t count(E2EFault f) const;
};

struct E2ECheck {
  E2EFault fault = E2EFault::kNone;  // kNone: accepted
  std::uint8_t counter = 0;
  std::uint8_t lost_before = 0;  // frames missing right before this one (counter gap)
  bool initial = false;          // first frame accepted after start or a timeout (no history)
  bool ok() const { return fault == E2EFault::kNone; }
};

class E2EChecker {
 public:
  // start_ns is when the timeout starts running before the first frame. Throws
  // std::invalid_argument unless max_delta is 1..7 and dlc 2..8 (start-up).
  explicit E2EChecker(const E2EConfig& config, std::uint64_t start_ns = 0);

  // Checks one frame that arrived under this message's CAN id; content_valid is the codec's
  // verdict on its values (decode before check). Order of checks: length, CRC (masquerade),
  // counter, content. A frame after a timeout is accepted as initial when its CRC holds and its
  // counter differs from the last accepted one (a frozen sender stays rejected). A loss
  // jump is rejected but resynchronises on its counter; repetition and wrong order do not.
  // Content-invalid frames keep the counter in step but do not refresh the timeout. O(dlc +
  // number of foreign data ids). No heap.
  E2ECheck check(const CanFrame& f, std::uint64_t now_ns, bool content_valid = true);

  // Receive timeout: true while no frame has been accepted for longer than timeout_ns (since
  // start_ns or the last accepted frame); counts each episode once. Always false when the
  // timeout is disabled. O(1).
  bool poll(std::uint64_t now_ns);
  bool timed_out() const { return timed_out_; }
  bool has_accepted() const { return synced_; }
  std::uint64_t last_accepted_ns() const { return last_ok_ns_; }
  // Restarts as after construction (history dropped, stats kept).
  void reset(std::uint64_t now_ns);

  const E2EStats& stats() const { return stats_; }
  const E2EConfig& config() const { return config_; }

 private:
  E2ECheck reject(E2EFault f, std::uint8_t counter);

  E2EConfig config_;
  E2EStats stats_;
  bool synced_ = false;    // counter steps are checked against last_counter_
  bool has_last_ = false;  // last_counter_ holds the last accepted counter (kept over timeouts)
  bool timed_out_ = false;
  std::uint8_t last_counter_ = 0;
  std::uint64_t last_ok_ns_ = 0;
};

}  // namespace vigil::ctl
