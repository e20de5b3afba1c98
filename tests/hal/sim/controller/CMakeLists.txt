vigil_module_tests(robot_sim DEPS vigil_robot_sim vigil_hal_posix)

# Black-box tests of vigil-robot-sim: exit codes and messages as a script sees them.
set(run ${PROJECT_SOURCE_DIR}/tests/support/expect_run.sh)
set(rsim $<TARGET_FILE:vigil-robot-sim>)
set(demo ${PROJECT_SOURCE_DIR}/hal/sim/scenarios/demo.yaml)
function(robot_sim_cli name code regex)
  add_test(NAME robot_sim_cli_${name} COMMAND ${run} ${code} "${regex}" -- ${rsim} ${ARGN})
  set_tests_properties(robot_sim_cli_${name} PROPERTIES LABELS "cli;sim" TIMEOUT 120)
endfunction()
robot_sim_cli(help 0 "usage: vigil-robot-sim" --help)
robot_sim_cli(no_args 2 "--scenario FILE is required")
robot_sim_cli(unknown_flag 2 "unknown argument '--bogus'" --scenario ${demo} --slcan /dev/null --bogus)
robot_sim_cli(no_transport 2 "exactly one of --slcan" --scenario ${demo})
robot_sim_cli(two_transports 2 "exactly one of --slcan" --scenario ${demo} --slcan /dev/null
              --socketcan can0)
robot_sim_cli(bad_cycle 2 "--cycle-ms needs an integer 1..1000, got '0'" --scenario ${demo}
              --slcan /dev/null --cycle-ms 0)
robot_sim_cli(bad_duration 2 "--duration needs a positive number" --scenario ${demo}
              --slcan /dev/null --duration soon)
robot_sim_cli(bad_link_id 2 "--link-id needs an integer 0..255, got '300'" --scenario ${demo}
              --slcan /dev/null --link-id 300)
robot_sim_cli(missing_scenario 2 "no_such\\.yaml" --scenario no_such.yaml --slcan /dev/null)
robot_sim_cli(bad_scenario 2 "position_count\\.yaml:[0-9]+: cameras\\[1\\]\\.position"
              --scenario ${PROJECT_SOURCE_DIR}/tests/hal/sim/bad_scenarios/position_count.yaml
              --slcan /dev/null)
robot_sim_cli(no_can0 1 "socketcan can0: socket" --scenario ${demo} --socketcan can0)
robot_sim_cli(no_tty 1 "slcan /dev/no_such_tty: open" --scenario ${demo} --slcan /dev/no_such_tty)
robot_sim_cli(bad_bitrate 1 "bit rate 300000 not supported" --scenario ${demo} --slcan /dev/null
              --bitrate 300000)

# Over a pty (SLCAN) and over a socketpair (struct can_frame, --can-fd) with an independent
# peer (robot_sim_peer.py: SLCAN text, struct can_frame and E2E written from
# CONTROLLER_LINK.md; the expected joint speed from the scenario file): speed 0.5 halves the
# joint speed, missing or corrupted limits stop it within 3-4 cycles, it resumes, SIGTERM ends it
# cleanly; python-can reads its candump log back.
find_program(VIGIL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(VIGIL_HOST_TOOLS AND VIGIL_SYSTEM_PYTHON)
  foreach(transport slcan socketpair)
    add_test(NAME robot_sim_peer_${transport}
             COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/robot_sim_peer.py
                     --sim ${rsim} --scenario ${demo} --transport ${transport}
                     --candump ${CMAKE_CURRENT_BINARY_DIR}/robot_sim_${transport}.candump)
    set_tests_properties(robot_sim_peer_${transport} PROPERTIES LABELS "oracle;sim" TIMEOUT 120)
  endforeach()
endif()
