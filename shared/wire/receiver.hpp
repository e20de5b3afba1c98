#pragma once
// The receiving end of the black channel (PROTOCOL.md section 6): per configured peer an
// Endpoint checks every datagram and message for IEC 61784-3's faults — corruption (CRC),
// repetition, loss, insertion, wrong order, delay, masquerade — and counts each. It trusts
// nothing: truncated, oversized, garbage, reordered and duplicated datagrams are rejected and
// counted, never crash. Caller-owned memory, no heap, no clock inside (now_ns is passed in).
//
// An endpoint is the network address a datagram came from (the caller maps its socket address
// to an endpoint index; datagrams from addresses it does not know go to Receiver as
// kUnknownEndpoint). Each endpoint is configured with the one source id it may carry.
// Not thread-safe: one thread (the one that reads the socket) owns a Receiver and its endpoints.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "shared/wire/error.hpp"
#include "shared/wire/fragment.hpp"
#include "shared/wire/message.hpp"
#include "shared/wire/payload_common.hpp"
#include "shared/wire/reassembler.hpp"

namespace vigil::wire {

// Why a datagram was rejected. Every datagram handed to an endpoint is counted exactly once:
// as stored (fragment of an incomplete message), as delivered (it completed an accepted
// message), or under one of these faults.
enum class Fault : std::uint8_t {
  kNone = 0,
  kTruncated,          // shorter than its headers say
  kOversize,           // datagram > max_datagram, message > buffer, counts > capacities
  kMalformed,          // garbage: bad magic/version/reserved/geometry/layout/values
  kCorrupted,          // CRC-32C mismatch (datagram or message)
  kDuplicateFragment,  // a fragment of the message being reassembled, again
  kRepetition,         // a message already accepted (same session and sequence)
  kWrongOrder,         // older than the last accepted message (or than the one in reassembly)
  kInsertion,          // not for this receiver, type not expected here, or unknown endpoint
  kDelay,              // timestamps too old, or ahead of the receiver's clock
  kMasquerade,         // source id other than the one configured for this endpoint
};
std::string_view to_string(Fault f);

struct LinkStats {
  std::uint64_t datagrams = 0;
  std::uint64_t fragments_stored = 0;   // fragments kept for a not-yet-complete message
  std::uint64_t messages_accepted = 0;  // each also counts its completing datagram
  // Rejections (see Fault).
  std::uint64_t truncated = 0;
  std::uint64_t oversize = 0;
  std::uint64_t malformed = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t duplicate_fragments = 0;
  std::uint64_t repetitions = 0;
  std::uint64_t wrong_order = 0;
  std::uint64_t insertions = 0;
  std::uint64_t delayed = 0;
  std::uint64_t masquerades = 0;
  // Events that are not rejections of the datagram at hand.
  std::uint64_t lost_messages = 0;        // sequence gaps before accepted messages, summed
  std::uint64_t incomplete_messages = 0;  // reassemblies dropped: superseded or timed out
  std::uint64_t session_restarts = 0;     // sender restarts accepted (new session id)

  std::uint64_t rejected() const {
    return truncated + oversize + malformed + corrupted + duplicate_fragments + repetitions +
           wrong_order + insertions + delayed + masquerades;
  }
  std::uint64_t count(Fault f) const;
};

struct EndpointConfig {
  std::uint16_t own_id = 0;           // this receiver: messages for other ids are insertions
  std::uint16_t expected_source = 0;  // the only source id accepted here (masquerade otherwise)
  std::uint64_t allowed_types = 0;    // mask of type_bit(): other payload types are insertions
  std::size_t max_datagram = kDefaultMaxDatagram;  // larger datagrams are oversize
  // Delay: checked when max_send_age_ns > 0. Rejects now - send_ns > max_send_age_ns,
  // send_ns - now > max_clock_ahead_ns, and (when > 0) now - capture_ns > max_capture_age_ns.
  std::uint64_t max_send_age_ns = 0;
  std::uint64_t max_capture_age_ns = 0;
  std::uint64_t max_clock_ahead_ns = 0;
  // An incomplete message older than this is dropped (0: only a newer message drops it).
  std::uint64_t reassembly_timeout_ns = 0;
  Limits limits;  // capacities payloads are validated against
};

struct Reception {
  Fault fault = Fault::kNone;  // kNone: stored, or delivered when `message` is true
  Error error = Error::kOk;    // codec detail behind a fault, where there is one
  bool message = false;        // header and payload hold an accepted message
  // Rejected for its time stamp alone (kDelay; kWrongOrder of a new session stamped before the
  // last accepted message, or of another session than forget_sender() named): otherwise valid,
  // and `header` is set.
  bool timing_only = false;
  MessageHeader header{};
  std::span<const std::byte> payload{};  // in the endpoint's buffer; valid until its next receive
  std::uint32_t lost_before = 0;         // messages missing right before this one (sequence gap)
  bool session_restart = false;          // first message of a new sender session
};

class Endpoint {
 public:
  // message_buffer: the largest message accepted; fragment_bits: 1 bit per fragment. Both must
  // outlive the endpoint.
  Endpoint(const EndpointConfig& config, std::span<std::byte> message_buffer,
           std::span<std::uint64_t> fragment_bits);
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;

  // Checks one datagram. O(datagram size), plus O(message size) for the message CRC and the
  // payload validation when it completes a message. No heap.
  Reception receive(std::span<const std::byte> datagram, std::uint64_t now_ns);
  // Applies the reassembly timeout without a datagram (call it once per cycle).
  void poll(std::uint64_t now_ns);

  const LinkStats& stats() const { return stats_; }
  const EndpointConfig& config() const { return config_; }
  bool has_accepted() const { return has_last_; }
  std::uint64_t last_accepted_ns() const { return last_accepted_ns_; }  // receiver's clock
  std::uint32_t last_sequence() const { return last_sequence_; }
  std::uint32_t last_session() const { return last_session_; }
  // Forgets the sender's session and sequence and takes `next_session`'s next valid message as a
  // first one; until then every other session is out of order, and the forgotten one stays so
  // (retired). For a sender known by other evidence to have restarted, as next_session, on a
  // clock that went back.
  void forget_sender(std::uint32_t next_session) {
    if (has_last_) {
      has_retired_ = true;
      retired_session_ = last_session_;
    }
    has_last_ = false;
    has_expected_ = true;
    expected_session_ = next_session;
  }

 private:
  Reception reject(Fault f, Error e = Error::kOk);
  Reception timing_only(Fault f, const MessageHeader& h);
  Reception complete(const FragmentHeader& f, std::uint64_t now_ns);
  bool delayed(const MessageHeader& h, std::uint64_t now_ns) const;

  EndpointConfig config_;
  Reassembler reassembler_;
  LinkStats stats_;
  bool has_last_ = false;
  bool has_retired_ = false;
  std::uint32_t retired_session_ = 0;
  bool has_expected_ = false;  // forget_sender(): only this session may come next
  std::uint32_t expected_session_ = 0;
  std::uint32_t last_session_ = 0;
  std::uint32_t last_sequence_ = 0;
  std::uint64_t last_send_ns_ = 0;
  std::uint64_t last_accepted_ns_ = 0;
};

namespace detail {
template <std::size_t MaxMessage, std::size_t MaxFragments>
struct EndpointStorage {
  std::array<std::byte, MaxMessage> message{};
  std::array<std::uint64_t, (MaxFragments + 63) / 64> bits{};
};
}  // namespace detail

// An endpoint that owns its buffers (storage is a base, so it exists before Endpoint uses it).
// Large: place it statically or in start-up memory, not on a small stack.
template <std::size_t MaxMessage, std::size_t MaxFragments>
class FixedEndpoint final : private detail::EndpointStorage<MaxMessage, MaxFragments>,
                            public Endpoint {
  using Storage = detail::EndpointStorage<MaxMessage, MaxFragments>;

 public:
  static_assert(MaxMessage >= kMessageHeaderSize && MaxFragments >= 1 &&
                MaxFragments <= kMaxFragments);
  explicit FixedEndpoint(const EndpointConfig& config)
      : Storage(), Endpoint(config, Storage::message, Storage::bits) {}
};

// Dispatches datagrams to endpoints by index and counts datagrams from unknown addresses.
class Receiver {
 public:
  static constexpr std::size_t kUnknownEndpoint = static_cast<std::size_t>(-1);

  explicit Receiver(std::span<Endpoint* const> endpoints) : endpoints_(endpoints) {}

  // endpoint >= number of endpoints (e.g. kUnknownEndpoint): counted as an insertion.
  Reception receive(std::size_t endpoint, std::span<const std::byte> datagram,
                    std::uint64_t now_ns);
  void poll(std::uint64_t now_ns);

  std::uint64_t unknown_endpoint_datagrams() const { return unknown_; }
  std::span<Endpoint* const> endpoints() const { return endpoints_; }

 private:
  std::span<Endpoint* const> endpoints_;
  std::uint64_t unknown_ = 0;
};

}  // namespace vigil::wire
