# Tests of the HIL runner (hal/sim/hil): the world bus and fault file (unit), vigil-hil's command
# line and the --lockstep option of the processes it starts (cli), and hardware-in-the-loop runs
# of the real processes (label hil).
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

# --lockstep FILE:SLOT of the three processes a run starts: bad values are clear errors. (The
# aarch64 cross build has no gateway: there these host-side checks are left out.)
if(TARGET vigil-cam AND TARGET vigil-gateway AND TARGET vigil-robot-sim)
set(demo ${PROJECT_SOURCE_DIR}/hal/sim/scenarios/demo.yaml)
set(board ${PROJECT_SOURCE_DIR}/boards/sim-host/board.yaml)
set(no_clock /nonexistent/lockstep.clock:0)
function(lockstep_cli name code regex)
  add_test(NAME lockstep_cli_${name} COMMAND ${run} ${code} "${regex}" -- ${ARGN})
  set_tests_properties(lockstep_cli_${name} PROPERTIES LABELS "cli;sim" TIMEOUT 120)
endfunction()
lockstep_cli(cam_no_slot 2 "--lockstep 'clock': expected FILE:SLOT" $<TARGET_FILE:vigil-cam>
             --board ${board} --scenario ${demo} --camera-id pmd1 --gateway 127.0.0.1:9
             --lockstep clock)
lockstep_cli(cam_bad_slot 2 "--lockstep 'clock:32': slot '32' is not an integer in 0\\.\\.31"
             $<TARGET_FILE:vigil-cam> --board ${board} --scenario ${demo} --camera-id pmd1
             --gateway 127.0.0.1:9 --lockstep clock:32)
lockstep_cli(cam_no_file 2 "--lockstep /nonexistent/lockstep\\.clock: lockstep: No such file"
             $<TARGET_FILE:vigil-cam> --board ${board} --scenario ${demo} --camera-id pmd1
             --gateway 127.0.0.1:9 --lockstep ${no_clock})
lockstep_cli(cam_not_a_clock 2 "demo\\.yaml: lockstep: not a lockstep clock file"
             $<TARGET_FILE:vigil-cam> --board ${board} --scenario ${demo} --camera-id pmd1
             --gateway 127.0.0.1:9 --lockstep ${demo}:0)
lockstep_cli(gateway_bad_slot 2 "--lockstep 'clock:x': slot 'x' is not an integer"
             $<TARGET_FILE:vigil-gateway> --config
             ${PROJECT_SOURCE_DIR}/tests/gateway/service/configs/gateway.yaml --lockstep clock:x)
lockstep_cli(gateway_no_file 2 "--lockstep /nonexistent/lockstep\\.clock: lockstep: No such file"
             $<TARGET_FILE:vigil-gateway> --config
             ${PROJECT_SOURCE_DIR}/tests/gateway/service/configs/gateway.yaml --lockstep
             ${no_clock})
lockstep_cli(robot_sim_no_slot 2 "--lockstep ':3': expected FILE:SLOT"
             $<TARGET_FILE:vigil-robot-sim> --scenario ${demo} --slcan /dev/null --lockstep :3)
lockstep_cli(robot_sim_no_file 2
             "--lockstep /nonexistent/lockstep\\.clock: lockstep: No such file"
             $<TARGET_FILE:vigil-robot-sim> --scenario ${demo} --slcan /dev/null --lockstep
             ${no_clock})
endif()

# Runs of the real processes, checked by independent Python (check_hil.py reads cycles.jsonl and
# truth.jsonl). They run on vigil-hil's default lockstep clock: simulated time waits for every
# process, so they pass in any build (a debug run of a 16 s scenario takes about 10-15 s here,
# an optimised one 2-3 s; --realtime needs an optimised build that keeps up with the wall clock).
find_program(VIGIL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(VIGIL_HOST_TOOLS AND VIGIL_SYSTEM_PYTHON)
  function(hil_run name)
    add_test(NAME hil_${name}
             COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_hil.py --hil ${hil}
                     --out ${CMAKE_CURRENT_BINARY_DIR}/run_${name} ${ARGN})
    # RUN_SERIAL: a run starts a process per camera; two at once would only share the 2 cores.
    set_tests_properties(hil_${name} PROPERTIES LABELS "hil" TIMEOUT 300 RUN_SERIAL TRUE)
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
  # A guarded pedestal round the base (FUSION.md), end to end: scenario -> vigil-hil's gateway
  # configuration -> fusion -> cycles.jsonl. Without the guard, this run's fused closest points
  # lie on the floor beside the base, inside the box; with it, none may.
  hil_run(guarded_base --scenario ${scenarios}/approach.yaml --expect guarded
          --guard=-0.8,-0.8,0,0.8,0.8,0.5)
  # Determinism (issue 5): two lockstep runs agree on every cycle and every truth sample, apart
  # from the gateway's wall-clock timings: with datagram loss, corruption and level changes
  # (SIGHUP) in any build; the demo cell (4 cameras, two colour at 30 fps) in optimised builds
  # (unoptimised, its 2 s take about 150 s per run here).
  function(hil_deterministic name)
    add_test(NAME hil_lockstep_deterministic_${name}
             COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_determinism.py --hil
                     ${hil} --out ${CMAKE_CURRENT_BINARY_DIR}/run_deterministic_${name} -- ${ARGN})
    set_tests_properties(hil_lockstep_deterministic_${name} PROPERTIES LABELS "hil" TIMEOUT 300
                                                                       RUN_SERIAL TRUE)
  endfunction()
  hil_deterministic(faults --scenario ${scenarios}/approach.yaml --faults
                    ${faults}/level_loss_corruption.yaml --duration 7)
  string(TOLOWER "${CMAKE_BUILD_TYPE}" build_type)
  if(build_type MATCHES "^(release|relwithdebinfo)$")
    hil_deterministic(demo --scenario ${demo} --duration 2)
  endif()
  # The wall clock, as on a real cell: only where the processes keep up (optimised builds).
  if(build_type MATCHES "^(release|relwithdebinfo)$")
    hil_run(camera_killed_realtime --realtime --scenario ${scenarios}/approach.yaml --faults
            ${faults}/camera_kill.yaml --expect camera_kill --camera pmd1 --at 6)
  endif()
endif()
