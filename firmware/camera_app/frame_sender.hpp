#pragma once
// Camera -> gateway messages: seals a payload written into the sender's message buffer
// (PROTOCOL.md 3), cuts it into datagrams (4) and sends them without blocking. The buffer is
// sized at start-up for the largest payload of any level. No heap per message.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "hal/api/datagram_link.hpp"
#include "shared/wire/message.hpp"

namespace vigil::firmware {

struct SenderCounters {
  std::uint64_t messages = 0;
  std::uint64_t datagrams = 0;
  std::uint64_t datagrams_dropped = 0;  // link refused or had no room
  std::uint64_t refused = 0;            // the gateway is not listening (standalone)
  std::uint64_t seal_errors = 0;
};

class FrameSender {
 public:
  FrameSender(std::uint16_t source, std::uint16_t destination, std::uint32_t session,
              std::size_t max_payload, std::size_t max_datagram);

  // Where the next payload goes.
  std::span<std::byte> payload_area();
  // Seals payload_area()[0, payload_size) and sends every datagram. Returns false when the
  // message could not be sealed (a programming error: counted) or not every datagram left.
  bool send(hal::DatagramLink& link, wire::PayloadType type, std::size_t payload_size,
            std::uint64_t capture_ns, std::uint64_t send_ns);

  const SenderCounters& counters() const { return counters_; }
  // The last send found the gateway not listening.
  bool peer_refused() const { return last_refused_; }

 private:
  wire::Sender sender_;
  std::uint16_t destination_;
  std::size_t max_datagram_;
  std::size_t message_capacity_;
  std::unique_ptr<std::byte[]> message_;
  std::unique_ptr<std::byte[]> datagram_;
  SenderCounters counters_;
  bool last_refused_ = false;
};

}  // namespace vigil::firmware
