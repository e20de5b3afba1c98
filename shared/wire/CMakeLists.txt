# Camera <-> gateway wire protocol (PROTOCOL.md): messages, payloads, fragmentation, reassembly
# and the receiver's black-channel checks. Caller-owned buffers, no heap.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
vigil_add_library(vigil_wire SOURCES ${srcs})
