#pragma once
// Pacing of a software frame source against a hal::Clock: frame i is due at due(i) (its
// capture time); dequeue waits for the next frame's due time, or gives up at the timeout. When
// the application fell behind by more than one frame, the frames it missed are skipped and the
// newest due one is delivered, as a camera that runs at its own rate and overwrites old
// buffers does (libdc1394's and V4L2's drop policy): the application never works on stale
// frames, and the skipped ones are counted as dropped. Header-only (templated on the due-time
// function); used by the simulator and replay sources.
#include <cstdint>
#include <limits>

#include "hal/api/clock.hpp"

namespace vigil::posix {

struct PacedFrame {
  bool ready = false;         // false: the timeout passed before the next frame was due
  std::uint64_t index = 0;    // the frame to deliver now
  std::uint64_t skipped = 0;  // due frames that were overtaken (dropped), index - next
};

inline std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) {
  return b > std::numeric_limits<std::uint64_t>::max() - a
             ? std::numeric_limits<std::uint64_t>::max()
             : a + b;
}

// Chooses among frames next..end-1 (end > next; end = UINT64_MAX for an endless source) the one
// to deliver, waiting on `clock` as needed. due(i) must be non-decreasing in i. Waits at most
// timeout_ns (0: never sleeps). O(log skipped) calls of due(); no heap.
template <class DueFn>
PacedFrame pace(hal::Clock& clock, std::uint64_t next, std::uint64_t end, std::uint64_t timeout_ns,
                DueFn&& due) {
  const std::uint64_t now = clock.now_ns();
  const std::uint64_t due_next = due(next);
  if (due_next > now) {
    const std::uint64_t deadline = saturating_add(now, timeout_ns);
    if (due_next > deadline) {
      if (timeout_ns > 0) clock.sleep_until(deadline);
      return {false, next, 0};
    }
    clock.sleep_until(due_next);
    return {true, next, 0};
  }
  // The newest due frame: gallop forward from next, then bisect. lo is due, hi is not (or end).
  std::uint64_t lo = next;
  std::uint64_t hi = end;
  for (std::uint64_t step = 1;; step = step > (std::uint64_t{1} << 62) ? step : 2 * step) {
    const std::uint64_t probe = saturating_add(lo, step);
    if (probe >= end) break;
    if (due(probe) > now) {
      hi = probe;
      break;
    }
    lo = probe;
  }
  while (hi - lo > 1) {
    const std::uint64_t mid = lo + (hi - lo) / 2;
    if (due(mid) <= now) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return {true, lo, lo - next};
}

}  // namespace vigil::posix
