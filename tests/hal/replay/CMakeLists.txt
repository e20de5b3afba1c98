vigil_module_tests(replay DEPS vigil_hal_replay vigil_hal_simsource vigil_sim)

# Recordings by other writers, read by replay_tests (those tests skip when run without them):
# vigil-sim --record itself (full-size cameras), and numpy + OpenCV (independent writers).
if(VIGIL_HOST_TOOLS AND TARGET replay_tests)
  set(sim_rec ${CMAKE_CURRENT_BINARY_DIR}/vigil_sim_recording)
  add_test(NAME replay_vigil_sim_record
           COMMAND $<TARGET_FILE:vigil-sim> --scenario ${PROJECT_SOURCE_DIR}/hal/sim/scenarios/demo.yaml
                   --record ${sim_rec} --frames 3)
  set_tests_properties(replay_vigil_sim_record PROPERTIES FIXTURES_SETUP replay_vigil_sim
                       LABELS "cli;replay" TIMEOUT 300)
  add_test(NAME replay_vigil_sim_recording
           COMMAND $<TARGET_FILE:replay_tests> --gtest_filter=ReplayVigilSim.*)
  set_tests_properties(replay_vigil_sim_recording PROPERTIES FIXTURES_REQUIRED replay_vigil_sim
                       ENVIRONMENT VIGIL_REPLAY_VIGIL_SIM_DIR=${sim_rec} LABELS "cli;replay"
                       TIMEOUT 600)

  find_program(VIGIL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(VIGIL_SYSTEM_PYTHON)
    set(np_rec ${CMAKE_CURRENT_BINARY_DIR}/numpy_recording)
    add_test(NAME replay_numpy_write
             COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/write_numpy_recording.py
                     ${np_rec})
    set_tests_properties(replay_numpy_write PROPERTIES FIXTURES_SETUP replay_numpy
                         LABELS "oracle;replay")
    add_test(NAME replay_numpy_opencv
             COMMAND $<TARGET_FILE:replay_tests> --gtest_filter=ReplayNumpyOpenCv.*)
    set_tests_properties(replay_numpy_opencv PROPERTIES FIXTURES_REQUIRED replay_numpy
                         ENVIRONMENT VIGIL_REPLAY_NUMPY_DIR=${np_rec} LABELS "oracle;replay")
  endif()
endif()
