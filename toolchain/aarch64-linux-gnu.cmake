# Cross build for aarch64 camera boards with Debian's g++-aarch64-linux-gnu and arm64 multiarch
# -dev packages; binaries run here under qemu-aarch64 (CTest uses the emulator automatically).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/aarch64-linux-gnu)

# Multiarch: libraries in /usr/lib/aarch64-linux-gnu, headers in /usr/include (shared by arches).
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)

# libyaml-cpp-dev:arm64 conflicts with the host package; use the arm64 runtime library with the
# host's (arch-independent) headers.
set(VIGIL_YAML_CPP_LIBRARY /usr/lib/aarch64-linux-gnu/libyaml-cpp.so.0.7 CACHE FILEPATH "")
