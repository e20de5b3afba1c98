vigil_module_tests(firmware DEPS vigil_firmware vigil_pipeline vigil_wire vigil_hal_simsource
                                   vigil_hal_posix vigil_hal_udp)

# Black-box tests of vigil-cam: exit codes and messages as a script sees them.
set(run ${PROJECT_SOURCE_DIR}/tests/support/expect_run.sh)
set(cam $<TARGET_FILE:vigil-cam>)
set(demo ${PROJECT_SOURCE_DIR}/hal/sim/scenarios/demo.yaml)
set(board ${PROJECT_SOURCE_DIR}/boards/sim-host/board.yaml)
set(bad ${CMAKE_CURRENT_SOURCE_DIR}/bad_boards)
set(gw --gateway 127.0.0.1:9)  # discard port: nobody answers, the camera runs standalone
function(cam_cli name code regex)
  add_test(NAME cam_cli_${name} COMMAND ${run} ${code} "${regex}" -- ${cam} ${ARGN})
  set_tests_properties(cam_cli_${name} PROPERTIES LABELS "cli;firmware" TIMEOUT 600)
endfunction()
cam_cli(help 0 "usage: vigil-cam" --help)
cam_cli(no_args 2 "--board FILE is required")
cam_cli(unknown_flag 2 "unknown option '--bogus'" --board ${board} --bogus)
cam_cli(missing_board 2 "no_such_board\\.yaml" --board ${bad}/no_such_board.yaml --scenario ${demo}
        --camera-id pmd1 ${gw})
cam_cli(bad_board 2 "ring_buffers\\.yaml:[0-9]+: ring_buffers" --board ${bad}/ring_buffers.yaml
        --scenario ${demo} --camera-id pmd1 ${gw})
cam_cli(pmd_backend 2 "backend pmd: .*SDK" --board ${bad}/pmd_backend.yaml --scenario ${demo}
        --camera-id pmd1 ${gw})
cam_cli(board_without_type 2 "colour_only\\.yaml.*pmd" --board ${bad}/colour_only.yaml
        --scenario ${demo} --camera-id pmd1 ${gw})
cam_cli(unknown_camera 2 "no camera 'pmd9' \\(cameras: pmd1, pmd2, col1, col2\\)" --board ${board}
        --scenario ${demo} --camera-id pmd9 ${gw})
cam_cli(bad_gateway 2 "--gateway '127.0.0.1:99999': port out of range" --board ${board}
        --scenario ${demo} --camera-id pmd1 --gateway 127.0.0.1:99999)
cam_cli(bad_level 2 "--level '7'" --board ${board} --scenario ${demo} --camera-id pmd1 ${gw}
        --level 7)
cam_cli(sim_board_with_camera_file 2 "backend sim needs --scenario" --board ${board} --camera
        ${PROJECT_SOURCE_DIR}/tests/shared/camera/no_such_camera.yaml ${gw})
# Standalone: no gateway answers; the robot state comes from the scenario's trajectory; the
# summary has per-stage median and p99 and the peak memory.
cam_cli(standalone_pmd_level5 0
        "gateway 127\\.0\\.0\\.1:9: no answer, standalone"
        --board ${board} --scenario ${demo} --camera-id pmd2 ${gw} --frames 20 --no-pacing)
cam_cli(standalone_pmd_stages 0 "^C\\.b distance +10 +[0-9.]+ +[0-9.]+"
        --board ${board} --scenario ${demo} --camera-id pmd2 ${gw} --frames 10 --no-pacing)
cam_cli(standalone_colour_level4 0 "\\(node 3, sim backend, level 4\\): 5 frames"
        --board ${board} --scenario ${demo} --camera-id col1 ${gw} --frames 5 --no-pacing
        --level 4)

# The issue's memory target: peak memory of vigil-cam for a PMD camera <= 32 MiB (not under the
# sanitizers, whose shadow memory and quarantine are not the product's).
if(NOT VIGIL_SANITIZE)
  add_test(NAME cam_peak_memory_pmd
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_peak_memory.sh 32 ${cam} --board ${board}
                   --scenario ${demo} --camera-id pmd1 ${gw} --frames 30 --no-pacing)
  set_tests_properties(cam_peak_memory_pmd PROPERTIES LABELS "cli;firmware" TIMEOUT 600)
endif()

# An independent gateway (Python, from PROTOCOL.md) changes the level at run time.
find_program(VIGIL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(VIGIL_SYSTEM_PYTHON)
  add_test(NAME cam_gateway_changes_level
           COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gateway_peer.py ${cam}
                   ${board} ${demo} pmd2 2 5 2)
  set_tests_properties(cam_gateway_changes_level PROPERTIES LABELS "cli;firmware" TIMEOUT 600)
endif()
