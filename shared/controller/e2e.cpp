// E2E protection and checking (see e2e.hpp and CONTROLLER_LINK.md section 3).
#include "shared/controller/e2e.hpp"

#include <stdexcept>

#include "shared/controller/crc8.hpp"

namespace vigil::ctl {

std::uint8_t e2e_crc(const CanFrame& f, std::uint16_t data_id) {
  Crc8 c;
  c.update(static_cast<std::uint8_t>(data_id & 0xFFu));
  c.update(static_cast<std::uint8_t>(data_id >> 8));
  const std::uint8_t n = f.dlc <= kMaxDlc ? f.dlc : kMaxDlc;
  for (std::uint8_t i = 1; i < n; ++i)
    c.update(f.data[i]);
  return c.value();
}

void e2e_protect(CanFrame& f, std::uint16_t data_id, std::uint8_t counter) {
  f.data[1] = static_cast<std::uint8_t>((f.data[1] & 0xF0u) | (counter & 0x0Fu));
  f.data[0] = e2e_crc(f, data_id);
}

void E2ESender::protect(CanFrame& f) {
  e2e_protect(f, data_id_, counter_);
  counter_ = static_cast<std::uint8_t>((counter_ + 1) % kCounterModulo);
}

std::string_view to_string(E2EFault f) {
  switch (f) {
    case E2EFault::kNone:
      return "none";
    case E2EFault::kLength:
      return "length";
    case E2EFault::kCorrupted:
      return "corrupted";
    case E2EFault::kMasquerade:
      return "masquerade";
    case E2EFault::kRepetition:
      return "repetition";
    case E2EFault::kWrongOrder:
      return "wrong_order";
    case E2EFault::kLoss:
      return "loss";
    case E2EFault::kInvalidValue:
      return "invalid_value";
    case E2EFault::kInsertion:
      return "insertion";
    case E2EFault::kTimeout:
      return "timeout";
  }
  return "unknown";
}

std::uint64_t E2EStats::count(E2EFault f) const {
  switch (f) {
    case E2EFault::kNone:
      return accepted;
    case E2EFault::kLength:
      return length_errors;
    case E2EFault::kCorrupted:
      return corrupted;
    case E2EFault::kMasquerade:
      return masquerades;
    case E2EFault::kRepetition:
      return repetitions;
    case E2EFault::kWrongOrder:
      return wrong_order;
    case E2EFault::kLoss:
      return loss_jumps;
    case E2EFault::kInvalidValue:
      return invalid_values;
    case E2EFault::kInsertion:
      return 0;
    case E2EFault::kTimeout:
      return timeouts;
  }
  return 0;
}

E2EChecker::E2EChecker(const E2EConfig& config, std::uint64_t start_ns)
    : config_(config), last_ok_ns_(start_ns) {
  if (config.max_delta < 1 || config.max_delta >= kCounterModulo / 2) {
    throw std::invalid_argument("e2e: max_delta must be 1..7");
  }
  if (config.dlc < 2 || config.dlc > kMaxDlc) throw std::invalid_argument("e2e: dlc must be 2..8");
}

void E2EChecker::reset(std::uint64_t now_ns) {
  synced_ = false;
  has_last_ = false;
  timed_out_ = false;
  last_ok_ns_ = now_ns;
}

bool E2EChecker::poll(std::uint64_t now_ns) {
  if (config_.timeout_ns == 0) return false;
  if (!timed_out_ && now_ns > last_ok_ns_ && now_ns - last_ok_ns_ > config_.timeout_ns) {
    timed_out_ = true;
    synced_ = false;  // history is stale: the next good frame starts afresh
    ++stats_.timeouts;
  }
  return timed_out_;
}

E2ECheck E2EChecker::reject(E2EFault f, std::uint8_t counter) {
  switch (f) {
    case E2EFault::kLength:
      ++stats_.length_errors;
      break;
    case E2EFault::kCorrupted:
      ++stats_.corrupted;
      break;
    case E2EFault::kMasquerade:
      ++stats_.masquerades;
      break;
    case E2EFault::kRepetition:
      ++stats_.repetitions;
      break;
    case E2EFault::kWrongOrder:
      ++stats_.wrong_order;
      break;
    case E2EFault::kLoss:
      ++stats_.loss_jumps;
      break;
    case E2EFault::kInvalidValue:
      ++stats_.invalid_values;
      break;
    default:
      break;
  }
  E2ECheck r;
  r.fault = f;
  r.counter = counter;
  return r;
}

E2ECheck E2EChecker::check(const CanFrame& f, std::uint64_t now_ns, bool content_valid) {
  ++stats_.frames;
  poll(now_ns);  // a frame arriving after the deadline meets a timed-out checker
  if (f.dlc != config_.dlc || f.remote || f.extended) {
    return reject(E2EFault::kLength, 0);
  }
  const std::uint8_t counter = e2e_counter(f);
  if (e2e_crc(f, config_.data_id) != f.data[0]) {
    for (const std::uint16_t id : config_.foreign_data_ids) {
      if (id != config_.data_id && e2e_crc(f, id) == f.data[0]) {
        return reject(E2EFault::kMasquerade, counter);
      }
    }
    return reject(E2EFault::kCorrupted, counter);
  }
  E2ECheck r;
  r.counter = counter;
  if (!synced_) {
    // After a timeout the history is stale, but a frozen sender repeating its last frame must
    // still not pass as a fresh start.
    if (has_last_ && counter == last_counter_) return reject(E2EFault::kRepetition, counter);
    r.initial = true;
  } else {
    const auto delta = static_cast<std::uint8_t>((counter - last_counter_) & 0x0Fu);
    if (delta == 0) return reject(E2EFault::kRepetition, counter);
    if (delta >= kCounterModulo / 2) return reject(E2EFault::kWrongOrder, counter);
    if (delta > config_.max_delta) {
      last_counter_ = counter;  // resynchronise: the sender is there, frames went missing
      stats_.lost_frames += delta - 1u;
      return reject(E2EFault::kLoss, counter);
    }
    r.lost_before = static_cast<std::uint8_t>(delta - 1u);
    stats_.lost_frames += r.lost_before;
  }
  synced_ = true;
  has_last_ = true;
  last_counter_ = counter;
  if (!content_valid) return reject(E2EFault::kInvalidValue, counter);
  last_ok_ns_ = now_ns;
  timed_out_ = false;
  ++stats_.accepted;
  return r;
}

}  // namespace vigil::ctl
