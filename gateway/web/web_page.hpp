#pragma once
// The live view's page: page.html with scene.js inlined, embedded at build time (CMakeLists.txt
// generates its definition), so the gateway serves one self-contained page and needs no files.
#include <string_view>

namespace vigil::web {

// The whole page. Static storage; O(1).
std::string_view page_html();

}  // namespace vigil::web
