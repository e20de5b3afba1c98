vigil_module_tests(camera DEPS vigil_camera vigil_camera_file ORACLE_DEPS ${OpenCV_LIBS})
# The workcell digest by an independent implementation against the value PROTOCOL.md states.
find_program(VIGIL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(VIGIL_SYSTEM_PYTHON)
  add_test(NAME workcell_digest_vector
           COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/workcell_digest_vector.py
                   ${PROJECT_SOURCE_DIR}/shared/wire/PROTOCOL.md)
  set_tests_properties(workcell_digest_vector PROPERTIES LABELS "oracle" TIMEOUT 30)
  add_test(NAME calibration_digest_vector
           COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/calibration_digest_vector.py
                   ${PROJECT_SOURCE_DIR}/shared/wire/PROTOCOL.md)
  set_tests_properties(calibration_digest_vector PROPERTIES LABELS "oracle" TIMEOUT 30)
endif()
