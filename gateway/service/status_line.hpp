#pragma once
// One line of text per cycle report, for the log's status line (once per status period) and for
// a person reading it: state, distance, limit, latency, and each camera's state and age.
#include <string>

#include "gateway/service/gateway.hpp"

namespace vigil::gateway {

// "state=monitoring d=1.234m d_send=1.180m limit=0.52 v=1.04m/s latency=62ms src=fused
//  shadow=0.12m3 cams=[1:L5 ok 41ms, 3:L3 silent 260ms] ctl=running faults=-"
// Allocates (the log is not on the cycle's allocation-free path).
std::string status_line(const CycleReport& r);

}  // namespace vigil::gateway
