#pragma once
// A 32-bit digest of a workcell (monitored volume, robot base, URDF text, guarded volumes), as a
// camera sends it in its status (PROTOCOL.md 5.5.1). The gateway compares it with its own: a
// camera running another cell's file cuts, renders and leaves out another cell, and its pieces or
// distance would disagree with the fusion's without any other sign. CRC-32C finds an accidental
// mismatch (a stale file on a board), not a forged one; the link's CRC is no authentication either.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "shared/camera/camera_file.hpp"

namespace vigil::cam {

// The bytes the digest is the CRC of (PROTOCOL.md 5.5.1): lengths quantised to 1 µm and the
// rotation to 1e-6 so that the same file read on two machines gives the same bytes; guards sorted,
// so their order in the file does not count. `urdf_text` is the content of w.robot_urdf.
std::vector<std::byte> workcell_digest_bytes(const Workcell& w, std::string_view urdf_text);

// CRC-32C of workcell_digest_bytes(w, urdf_text), never 0 (0 on the wire means "no digest").
std::uint32_t workcell_digest(const Workcell& w, std::string_view urdf_text);

// Same, reading the URDF from w.robot_urdf. At start-up only (it reads a file and allocates).
// Throws config::Error naming the file when it cannot be read.
std::uint32_t workcell_digest(const Workcell& w);

}  // namespace vigil::cam
