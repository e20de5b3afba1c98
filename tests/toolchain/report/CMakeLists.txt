# toolchain/report/vigil_report.py on generated run folders (good, malformed, missing files).
find_program(VIGIL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(VIGIL_SYSTEM_PYTHON)
  add_test(NAME report_vigil_report
           COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_vigil_report.py
                   ${PROJECT_SOURCE_DIR}/toolchain/report/vigil_report.py ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(report_vigil_report PROPERTIES LABELS "cli;report" TIMEOUT 120)
endif()
