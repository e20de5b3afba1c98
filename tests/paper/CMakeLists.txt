# The paper's experiments rerun in simulation (issue 5): vigil-paper runs the real camera and
# gateway code in-process (paper_rig.hpp) and writes Figs. 4, 6, 7, 8 and 9 as CSV + markdown;
# plot_figures.py draws them as SVG. `cmake --build ... --target paper-figures` makes the full
# set (the paper's frame counts) in <build>/paper; CTest label `paper` runs the quick set.
add_executable(vigil-paper vigil_paper_main.cpp figures.cpp paper_rig.cpp)
target_link_libraries(vigil-paper PRIVATE vigil_gateway_service vigil_firmware vigil_sim
                                          vigil_warnings)
target_compile_definitions(vigil-paper PRIVATE VIGIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_program(VIGIL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(plot ${CMAKE_CURRENT_SOURCE_DIR}/plot_figures.py)
add_custom_target(paper-figures
  COMMAND $<TARGET_FILE:vigil-paper> --out ${PROJECT_BINARY_DIR}
  COMMAND ${VIGIL_SYSTEM_PYTHON} ${plot} ${PROJECT_BINARY_DIR}/paper
  DEPENDS vigil-paper
  COMMENT "Rerunning the paper's experiments (Figs. 4, 6-9) into ${PROJECT_BINARY_DIR}/paper"
  USES_TERMINAL)

# Optimised builds only (like the HIL runs): the quick set renders and fuses a few hundred
# multi-camera frames, minutes in a debug or sanitizer build for nothing those builds add.
string(TOLOWER "${CMAKE_BUILD_TYPE}" paper_build_type)
if(VIGIL_BUILD_TESTS AND VIGIL_SYSTEM_PYTHON AND paper_build_type MATCHES "^(release|relwithdebinfo)$")
  add_test(NAME paper_figures_quick
           COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_figures.py
                   $<TARGET_FILE:vigil-paper> ${plot} ${CMAKE_CURRENT_BINARY_DIR}/quick)
  set_tests_properties(paper_figures_quick PROPERTIES LABELS "paper" TIMEOUT 900)
endif()
