#pragma once
// Gateway-side messages for the firmware tests, built with the wire codec (shared/wire) the
// gateway uses, and a decoder of what the camera sent.
#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

#include "shared/wire/fragment.hpp"
#include "shared/wire/message.hpp"
#include "shared/wire/payload_control.hpp"
#include "shared/wire/receiver.hpp"

namespace vigil::firmware::test {

using Bytes = std::vector<std::byte>;

// Seals a payload as the gateway (source id `source`) and cuts it into datagrams.
template <class Encode>
std::vector<Bytes> gateway_datagrams(wire::Sender& sender, wire::PayloadType type,
                                     std::uint16_t destination, std::uint64_t now_ns,
                                     Encode&& encode) {
  Bytes message(4096);
  const auto n = encode(wire::payload_area(message));
  EXPECT_TRUE(n.ok());
  const auto sealed = sender.seal(type, destination, now_ns, now_ns, message, n.value);
  EXPECT_TRUE(sealed.ok());
  message.resize(sealed.value);
  std::vector<Bytes> out;
  for (std::size_t i = 0; i < wire::fragment_count(message.size(), 1472); ++i) {
    Bytes d(1472);
    const auto f = wire::write_fragment(message, i, 1472, d);
    EXPECT_TRUE(f.ok());
    d.resize(f.value);
    out.push_back(d);
  }
  return out;
}

}  // namespace vigil::firmware::test
