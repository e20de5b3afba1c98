# fuzz_decoder.cpp is a libFuzzer target built by run_fuzz.sh with clang, not by CMake.
vigil_module_tests(wire DEPS vigil_wire)
