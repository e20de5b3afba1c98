#pragma once
// JSON text written into a caller's fixed buffer with printf formats, for the cycle log and the
// scene snapshots: no heap, and an overflow is visible (ok() false) instead of a cut record.
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <span>

#include "gateway/fusion/fusion.hpp"
#include "shared/geometry/types.hpp"

namespace vigil::gateway {

struct JsonText {
  std::span<char> out;
  std::size_t n = 0;
  bool ok = true;

  // Appends printf-formatted text; on overflow marks the text failed and appends nothing more.
  template <class... A>
  void put(const char* fmt, A... a) {
    if (!ok) return;
    const int k = std::snprintf(out.data() + n, out.size() - n, fmt, a...);
    if (k < 0 || static_cast<std::size_t>(k) >= out.size() - n) {
      ok = false;
      return;
    }
    n += static_cast<std::size_t>(k);
  }
  // A number, or null when it is absent or not finite (JSON has no inf/nan).
  void number_or_null(double v, bool has) {
    if (has && std::isfinite(v)) {
      put("%.6f", v);
    } else {
      put("null");
    }
  }
  void vec(const geo::Vec3& p) { put("[%.4f,%.4f,%.4f]", p.x(), p.y(), p.z()); }
  // ,"key":<number or null> and ,"key":[x,y,z]
  void field_number_or_null(const char* key, bool has, double v) {
    put(",\"%s\":", key);
    number_or_null(v, has);
  }
  void field_vec(const char* key, const geo::Vec3& p) {
    put(",\"%s\":", key);
    vec(p);
  }
};

inline const char* source_name(fusion::Source src) {
  switch (src) {
    case fusion::Source::kFused:
      return "fused";
    case fusion::Source::kLevel5:
      return "level5";
    case fusion::Source::kNone:
      break;
  }
  return "none";
}

}  // namespace vigil::gateway
