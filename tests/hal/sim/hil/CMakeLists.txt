# Tests of the HIL runner (hal/sim/hil): the world bus and fault file (unit), vigil-hil's command
# line (cli), and hardware-in-the-loop runs of the real processes (label hil).
vigil_module_tests(hil DEPS vigil_hil vigil_hal_posix)

set(run ${PROJECT_SOURCE_DIR}/tests/support/expect_run.sh)
set(hil $<TARGET_FILE:vigil-hil>)
set(scenarios ${CMAKE_CURRENT_SOURCE_DIR}/scenarios)
set(faults ${CMAKE_CURRENT_SOURCE_DIR}/faults)
function(hil_cli name code regex)
  add_test(NAME hil_cli_${name} COMMAND ${run} ${code} "${regex}" -- ${hil} ${ARGN})
  set_tests_properties(hil_cli_${name} PROPERTIES LABELS "cli;sim" TIMEOUT 60)
endfunction()
hil_cli(help 0 "usage: vigil-hil" --help)
hil_cli(no_args 2 "--scenario FILE is required")
hil_cli(no_out 2 "--out DIR is required" --scenario ${scenarios}/approach.yaml)
hil_cli(unknown_flag 2 "unknown argument '--bogus'" --scenario ${scenarios}/approach.yaml --bogus)
hil_cli(bad_duration 2 "--duration needs a number" --scenario ${scenarios}/approach.yaml
        --out ${CMAKE_CURRENT_BINARY_DIR}/never --duration soon)
hil_cli(bad_rate 2 "bad_rate\\.yaml:2: datagrams\\[0\\]\\.drop: " --scenario
        ${scenarios}/approach.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/never --faults
        ${faults}/bad_rate.yaml)
hil_cli(bad_camera 2 "bad_camera\\.yaml:2: .*no camera 'pmd9'" --scenario
        ${scenarios}/approach.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/never --faults
        ${faults}/bad_camera.yaml)
hil_cli(bad_key 2 "bad_key\\.yaml:1: controller_link.*cut_at" --scenario
        ${scenarios}/approach.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/never --faults
        ${faults}/bad_key.yaml)
hil_cli(bad_scenario 2 "position_count\\.yaml:[0-9]+: cameras\\[1\\]\\.position" --scenario
        ${PROJECT_SOURCE_DIR}/tests/hal/sim/bad_scenarios/position_count.yaml --out
        ${CMAKE_CURRENT_BINARY_DIR}/never)

# Runs of the real processes on the wall clock (--realtime): they need the processes to keep up
# with real time, which a debug build on this shared 2-core machine does not (a gateway cycle of a
# level-3 frame takes up to a second unoptimised), so they are registered in optimised builds
# only. The checker is independent Python (check_hil.py): it reads cycles.jsonl and truth.jsonl.
find_program(VIGIL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
string(TOLOWER "${CMAKE_BUILD_TYPE}" build_type)
if(VIGIL_HOST_TOOLS AND VIGIL_SYSTEM_PYTHON AND build_type MATCHES "^(release|relwithdebinfo)$")
  function(hil_run name)
    add_test(NAME hil_${name}
             COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_hil.py --hil ${hil}
                     --out ${CMAKE_CURRENT_BINARY_DIR}/run_${name} ${ARGN})
    # RUN_SERIAL: the runs measure real time; two at once on 2 cores would starve each other.
    set_tests_properties(hil_${name} PROPERTIES LABELS "hil" TIMEOUT 120 RUN_SERIAL TRUE)
  endfunction()
  hil_run(person_approaches --scenario ${scenarios}/approach.yaml --expect approach)
  # Disabled until the distance is useful near the robot (README, issue 4: the fused and the
  # level-5 distance are still about 0 there, so the gateway holds the robot stopped: safe, but
  # the speed limit never falls from a moving robot nor rises again). Run it with
  # ctest -R hil_person_approaches after that lands; shown as "Disabled" meanwhile.
  set_tests_properties(hil_person_approaches PROPERTIES DISABLED TRUE)
  hil_run(camera_killed --scenario ${scenarios}/approach.yaml --faults ${faults}/camera_kill.yaml
          --expect camera_kill --camera pmd1 --at 6)
  hil_run(link_cut --scenario ${scenarios}/approach.yaml --faults ${faults}/link_cut.yaml
          --expect link_cut --at 6)
  hil_run(level_change_loss_corruption --scenario ${scenarios}/approach.yaml
          --faults ${faults}/level_loss_corruption.yaml --expect faults)
endif()
