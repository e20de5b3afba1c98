#include "firmware/camera_app/frame_sender.hpp"

#include "shared/wire/fragment.hpp"

namespace vigil::firmware {

FrameSender::FrameSender(std::uint16_t source, std::uint16_t destination, std::uint32_t session,
                         std::size_t max_payload, std::size_t max_datagram)
    : sender_(source, session),
      destination_(destination),
      max_datagram_(max_datagram),
      message_capacity_(wire::kMessageHeaderSize + max_payload),
      message_(std::make_unique<std::byte[]>(message_capacity_)),
      datagram_(std::make_unique<std::byte[]>(max_datagram)) {}

std::span<std::byte> FrameSender::payload_area() {
  return wire::payload_area(std::span<std::byte>(message_.get(), message_capacity_));
}

bool FrameSender::send(hal::DatagramLink& link, wire::PayloadType type, std::size_t payload_size,
                       std::uint64_t capture_ns, std::uint64_t send_ns) {
  const std::span<std::byte> message(message_.get(), message_capacity_);
  const auto sealed = sender_.seal(type, destination_, capture_ns, send_ns, message, payload_size);
  if (!sealed.ok()) {
    ++counters_.seal_errors;
    return false;
  }
  const std::span<const std::byte> whole = message.first(sealed.value);
  const std::size_t count = wire::fragment_count(whole.size(), max_datagram_);
  const std::span<std::byte> datagram(datagram_.get(), max_datagram_);
  bool all = count > 0;
  last_refused_ = false;
  for (std::size_t i = 0; i < count; ++i) {
    const auto f = wire::write_fragment(whole, i, max_datagram_, datagram);
    if (!f.ok()) {
      ++counters_.seal_errors;
      return false;
    }
    const hal::LinkResult r = link.send(datagram.first(f.value));
    if (r.status == hal::LinkStatus::kOk) {
      ++counters_.datagrams;
      continue;
    }
    all = false;
    ++counters_.datagrams_dropped;
    if (r.status == hal::LinkStatus::kRefused) {
      ++counters_.refused;
      last_refused_ = true;
      // The rest of this message cannot arrive complete: do not flood a port nobody listens on.
      counters_.datagrams_dropped += count - i - 1;
      break;
    }
  }
  ++counters_.messages;
  return all;
}

}  // namespace vigil::firmware
