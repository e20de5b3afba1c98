# Camera network transport: UDP over IPv4 (UdpLink) and an in-memory pair for tests (LoopbackPair).
vigil_add_library(vigil_hal_udp SOURCES endpoint.cpp udp_link.cpp udp_port.cpp memory_link.cpp)
