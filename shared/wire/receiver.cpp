#include "shared/wire/receiver.hpp"

#include "shared/wire/payload.hpp"
#include "shared/wire/sequence.hpp"

namespace vigil::wire {

std::string_view to_string(Fault f) {
  switch (f) {
    case Fault::kNone:
      return "none";
    case Fault::kTruncated:
      return "truncated";
    case Fault::kOversize:
      return "oversize";
    case Fault::kMalformed:
      return "malformed";
    case Fault::kCorrupted:
      return "corrupted";
    case Fault::kDuplicateFragment:
      return "duplicate fragment";
    case Fault::kRepetition:
      return "repetition";
    case Fault::kWrongOrder:
      return "wrong order";
    case Fault::kInsertion:
      return "insertion";
    case Fault::kDelay:
      return "delay";
    case Fault::kMasquerade:
      return "masquerade";
  }
  return "unknown fault";
}

std::uint64_t LinkStats::count(Fault f) const {
  switch (f) {
    case Fault::kNone:
      return 0;
    case Fault::kTruncated:
      return truncated;
    case Fault::kOversize:
      return oversize;
    case Fault::kMalformed:
      return malformed;
    case Fault::kCorrupted:
      return corrupted;
    case Fault::kDuplicateFragment:
      return duplicate_fragments;
    case Fault::kRepetition:
      return repetitions;
    case Fault::kWrongOrder:
      return wrong_order;
    case Fault::kInsertion:
      return insertions;
    case Fault::kDelay:
      return delayed;
    case Fault::kMasquerade:
      return masquerades;
  }
  return 0;
}

namespace {

// Codec errors of a datagram or message, as faults.
Fault fault_of(Error e) {
  switch (e) {
    case Error::kTruncated:
      return Fault::kTruncated;
    case Error::kBadCrc:
      return Fault::kCorrupted;
    case Error::kCapacity:
      return Fault::kOversize;
    default:
      return Fault::kMalformed;
  }
}

}  // namespace

Endpoint::Endpoint(const EndpointConfig& config, std::span<std::byte> message_buffer,
                   std::span<std::uint64_t> fragment_bits)
    : config_(config), reassembler_(message_buffer, fragment_bits) {}

// Rejected for its time stamp alone: the caller may see who sent it (a sender without a time
// reference yet stamps with its own clock, and needs to be told the time).
Reception Endpoint::timing_only(Fault f, const MessageHeader& h) {
  Reception r = reject(f);
  r.header = h;
  r.timing_only = true;
  return r;
}

Reception Endpoint::reject(Fault f, Error e) {
  switch (f) {
    case Fault::kNone:
      break;
    case Fault::kTruncated:
      ++stats_.truncated;
      break;
    case Fault::kOversize:
      ++stats_.oversize;
      break;
    case Fault::kMalformed:
      ++stats_.malformed;
      break;
    case Fault::kCorrupted:
      ++stats_.corrupted;
      break;
    case Fault::kDuplicateFragment:
      ++stats_.duplicate_fragments;
      break;
    case Fault::kRepetition:
      ++stats_.repetitions;
      break;
    case Fault::kWrongOrder:
      ++stats_.wrong_order;
      break;
    case Fault::kInsertion:
      ++stats_.insertions;
      break;
    case Fault::kDelay:
      ++stats_.delayed;
      break;
    case Fault::kMasquerade:
      ++stats_.masquerades;
      break;
  }
  Reception r;
  r.fault = f;
  r.error = e;
  return r;
}

void Endpoint::poll(std::uint64_t now_ns) {
  if (config_.reassembly_timeout_ns > 0 &&
      reassembler_.expire(now_ns, config_.reassembly_timeout_ns)) {
    ++stats_.incomplete_messages;
  }
}

Reception Endpoint::receive(std::span<const std::byte> datagram, std::uint64_t now_ns) {
  ++stats_.datagrams;
  poll(now_ns);
  if (datagram.size() > config_.max_datagram) return reject(Fault::kOversize);

  FragmentHeader f;
  std::span<const std::byte> data;
  if (Error e = parse_fragment(datagram, f, data); e != Error::kOk) return reject(fault_of(e), e);
  // Masquerade before anything else can change state: a datagram claiming another source never
  // touches this endpoint's reassembly or sequence.
  if (f.source != config_.expected_source) return reject(Fault::kMasquerade);
  if (has_last_ && f.session == last_session_) {
    const std::int64_t d = sequence_delta(last_sequence_, f.sequence);
    if (d == 0) return reject(Fault::kRepetition);
    if (d < 0) return reject(Fault::kWrongOrder);
  }

  const Reassembler::AddResult a = reassembler_.add(f, data, now_ns);
  if (a.dropped_incomplete) ++stats_.incomplete_messages;
  switch (a.outcome) {
    case Reassembler::Outcome::kPending:
      ++stats_.fragments_stored;
      return Reception{};
    case Reassembler::Outcome::kComplete:
      return complete(f, now_ns);
    case Reassembler::Outcome::kDuplicate:
      return reject(Fault::kDuplicateFragment);
    case Reassembler::Outcome::kStale:
      return reject(Fault::kWrongOrder);
    case Reassembler::Outcome::kTooLarge:
      return reject(Fault::kOversize, Error::kCapacity);
    case Reassembler::Outcome::kInconsistent:
      return reject(Fault::kMalformed, Error::kBadValue);
  }
  return reject(Fault::kMalformed);
}

bool Endpoint::delayed(const MessageHeader& h, std::uint64_t now_ns) const {
  if (config_.max_send_age_ns == 0) return false;
  if (h.send_ns > now_ns) {
    if (h.send_ns - now_ns > config_.max_clock_ahead_ns) return true;
  } else if (now_ns - h.send_ns > config_.max_send_age_ns) {
    return true;
  }
  // Checked also when send_ns is (tolerably) ahead: an old capture sent late is still old.
  return config_.max_capture_age_ns > 0 && now_ns > h.capture_ns &&
         now_ns - h.capture_ns > config_.max_capture_age_ns;
}

Reception Endpoint::complete(const FragmentHeader& f, std::uint64_t now_ns) {
  const std::span<const std::byte> message = reassembler_.message();
  MessageHeader h;
  if (Error e = open_message(message, h); e != Error::kOk) return reject(fault_of(e), e);
  if (h.source != config_.expected_source) return reject(Fault::kMasquerade);
  if (h.session != f.session || h.sequence != f.sequence) {
    return reject(Fault::kMalformed, Error::kBadValue);
  }
  if (h.destination != config_.own_id && h.destination != kBroadcast) {
    return reject(Fault::kInsertion);
  }
  if ((config_.allowed_types & type_bit(h.type)) == 0) return reject(Fault::kInsertion);
  const std::span<const std::byte> payload = message_payload(message);
  if (Error e = validate_payload(h.type, payload, config_.limits); e != Error::kOk) {
    return reject(fault_of(e), e);
  }

  if (has_retired_ && h.session == retired_session_) return reject(Fault::kWrongOrder);
  // Another session than the one expected after forget_sender(): a question of which sender
  // restarted, so its caller may weigh it as evidence again (a gateway in a restart loop).
  if (has_expected_ && h.session != expected_session_) return timing_only(Fault::kWrongOrder, h);
  std::uint32_t lost = 0;
  bool restart = false;
  if (has_last_ && h.session == last_session_) {
    const std::int64_t d = sequence_delta(last_sequence_, h.sequence);
    if (d == 0) return reject(Fault::kRepetition);
    if (d < 0) return reject(Fault::kWrongOrder);
    lost = static_cast<std::uint32_t>(d - 1);
  } else if (has_last_) {
    // A new session is a sender restart only if it is newer in time than what we accepted;
    // otherwise it is an old session's message arriving late.
    if (h.send_ns <= last_send_ns_) return timing_only(Fault::kWrongOrder, h);
    restart = true;
  }
  if (delayed(h, now_ns)) return timing_only(Fault::kDelay, h);

  has_last_ = true;
  has_expected_ = false;
  last_session_ = h.session;
  last_sequence_ = h.sequence;
  last_send_ns_ = h.send_ns;
  last_accepted_ns_ = now_ns;
  ++stats_.messages_accepted;
  stats_.lost_messages += lost;
  if (restart) ++stats_.session_restarts;

  Reception r;
  r.message = true;
  r.header = h;
  r.payload = payload;
  r.lost_before = lost;
  r.session_restart = restart;
  return r;
}

Reception Receiver::receive(std::size_t endpoint, std::span<const std::byte> datagram,
                            std::uint64_t now_ns) {
  if (endpoint >= endpoints_.size() || endpoints_[endpoint] == nullptr) {
    ++unknown_;
    Reception r;
    r.fault = Fault::kInsertion;
    return r;
  }
  return endpoints_[endpoint]->receive(datagram, now_ns);
}

void Receiver::poll(std::uint64_t now_ns) {
  for (Endpoint* e : endpoints_) {
    if (e != nullptr) e->poll(now_ns);
  }
}

}  // namespace vigil::wire
