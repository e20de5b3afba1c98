vigil_module_tests(sim DEPS vigil_sim vigil_hal_simsource ORACLE_DEPS ${OpenCV_LIBS})

# Black-box tests of the vigil-sim executable: exit codes and messages as a script sees them.
set(run ${PROJECT_SOURCE_DIR}/tests/support/expect_run.sh)
set(sim $<TARGET_FILE:vigil-sim>)
set(demo ${PROJECT_SOURCE_DIR}/hal/sim/scenarios/demo.yaml)
set(bad ${CMAKE_CURRENT_SOURCE_DIR}/bad_scenarios)
function(sim_cli name code regex)
  add_test(NAME sim_cli_${name} COMMAND ${run} ${code} "${regex}" -- ${sim} ${ARGN})
  set_tests_properties(sim_cli_${name} PROPERTIES LABELS "cli;sim" TIMEOUT 300)
endfunction()
sim_cli(demo_runs 0 "cam=pmd1 frame=0 .*d_min=" --scenario ${demo} --frames 3)
sim_cli(help 0 "usage: vigil-sim" --help)
sim_cli(no_args 2 "usage: vigil-sim")
sim_cli(unknown_flag 2 "unknown.*--bogus" --scenario ${demo} --bogus)
sim_cli(bad_frames 2 "--frames" --scenario ${demo} --frames zero)
sim_cli(missing_scenario 2 "no_such\\.yaml" --scenario ${bad}/no_such.yaml)
sim_cli(position_count 2 "position_count\\.yaml:[0-9]+: cameras\\[1\\]\\.position: expected 3 numbers, got 2"
        --scenario ${bad}/position_count.yaml)
sim_cli(unknown_key 2 "unknown_key\\.yaml:[0-9]+: .*fsp" --scenario ${bad}/unknown_key.yaml)
sim_cli(yaml_syntax 2 "yaml_syntax\\.yaml:[0-9]+:" --scenario ${bad}/yaml_syntax.yaml)
sim_cli(missing_urdf 2 "urdf" --scenario ${bad}/missing_urdf.yaml)
sim_cli(background_frames_without_record 2 "--background-frames needs --record DIR"
        --scenario ${demo} --background-frames 3)
sim_cli(bad_background_frames 2 "--background-frames needs an integer 0\\.\\.100000, got 'x'"
        --scenario ${demo} --record ${CMAKE_CURRENT_BINARY_DIR}/never_written --background-frames x)

# The recording is read back by independent readers (numpy, OpenCV's Python bindings). Debian's
# python3 has them; a python3 earlier on PATH (pyenv) may not.
find_program(VIGIL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(VIGIL_HOST_TOOLS AND VIGIL_SYSTEM_PYTHON)
  add_test(NAME sim_recording_numpy_opencv
           COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_recording.py
                   --run ${sim} --scenario ${demo} --frames 3)
  set_tests_properties(sim_recording_numpy_opencv PROPERTIES LABELS "oracle;sim" TIMEOUT 600)
endif()
vigil_optional_subdirectory(controller)
vigil_optional_subdirectory(hil)
