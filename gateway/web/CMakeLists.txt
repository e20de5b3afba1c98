# The gateway's live web view: HTTP server (no threads, non-blocking) and its page. The page is
# page.html with scene.js inlined, embedded into the library at build time.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/page.html VIGIL_PAGE)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/scene.js VIGIL_SCENE_JS)
string(REPLACE "/*VIGIL_SCENE_JS*/" "${VIGIL_SCENE_JS}" VIGIL_PAGE "${VIGIL_PAGE}")
string(LENGTH "${VIGIL_PAGE}" page_length)
if(page_length GREATER 65000)
  message(FATAL_ERROR "gateway/web: the page is ${page_length} bytes; a string literal over 64 KiB "
                      "is not portable (-Woverlength-strings): split it")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page.html
                                                               ${CMAKE_CURRENT_SOURCE_DIR}/scene.js)
configure_file(web_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/web_page.cpp @ONLY)
vigil_add_library(vigil_gateway_web SOURCES http.cpp web_server.cpp
                  ${CMAKE_CURRENT_BINARY_DIR}/web_page.cpp DEPS vigil_hal_udp)
