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

# vigil-cam on a vigil-sim recording: it learns its background from the empty-cell frames
# vigil-sim records first (hal/sim/RECORDING.md), then processes the scenario's frames
# standalone (no robot state without a gateway: level 5 stops after B.a, distance 0) and prints
# its per-stage summary; too few empty-cell frames are refused, naming the file and the key.
if(VIGIL_HOST_TOOLS AND TARGET vigil-cam AND TARGET vigil-sim)
  set(on_rec ${CMAKE_CURRENT_SOURCE_DIR}/cam_on_recording.sh $<TARGET_FILE:vigil-sim>
      $<TARGET_FILE:vigil-cam> ${PROJECT_SOURCE_DIR}/hal/sim/scenarios/demo.yaml
      ${CMAKE_CURRENT_SOURCE_DIR}/replay_board.yaml)
  add_test(NAME replay_cam_on_recording_pmd
           COMMAND ${on_rec} pmd2 12 "" 0
                   "learned the background from 64 frames"
                   "replay backend, level 5\\): 12 frames, 0 dropped, 0 corrupt"
                   "^stage +samples +median_us +p99_us"
                   "^A\\.a segment +12 +[0-9.]+ +[0-9.]+"
                   "^B\\.a robot +12 +[0-9.]+ +[0-9.]+")
  add_test(NAME replay_cam_on_recording_colour
           COMMAND ${on_rec} col1 6 "" 0
                   "learned the background from 16 frames"
                   "replay backend, level [0-5]\\): 6 frames, 0 dropped, 0 corrupt"
                   "^A\\.a segment +6 +[0-9.]+ +[0-9.]+")
  add_test(NAME replay_cam_on_recording_too_few_empty_frames
           COMMAND ${on_rec} pmd2 3 "--background-frames 5" 2
                   "camera\\.yaml: background_frames: the recording shows the empty cell in 5 frames, the pipeline learns its background from 64")
  set_tests_properties(replay_cam_on_recording_pmd replay_cam_on_recording_colour
                       replay_cam_on_recording_too_few_empty_frames
                       PROPERTIES LABELS "cli;replay" TIMEOUT 600)
endif()
