#pragma once
// The E2E checker settings of one received message, as both ends of the link derive them from
// their receiver configuration (link id, counter step bound, foreign data ids).
#include <cstdint>
#include <span>

#include "shared/controller/e2e.hpp"
#include "shared/controller/messages.hpp"

namespace vigil::ctl {

inline E2EConfig rx_config(MessageId m, std::uint8_t link_id, std::uint8_t max_delta,
                           std::uint64_t timeout_ns,
                           std::span<const std::uint16_t> foreign_data_ids) {
  E2EConfig e;
  e.data_id = data_id(m, link_id);
  e.dlc = 8;
  e.max_delta = max_delta;
  e.timeout_ns = timeout_ns;
  e.foreign_data_ids = foreign_data_ids;
  return e;
}

}  // namespace vigil::ctl
