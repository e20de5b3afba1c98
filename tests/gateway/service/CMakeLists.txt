vigil_module_tests(gateway_service DEPS vigil_gateway_service vigil_firmware vigil_hal_simsource)

# Black-box tests of the vigil-gateway executable: exit codes and messages as a script sees them.
set(run ${PROJECT_SOURCE_DIR}/tests/support/expect_run.sh)
set(gw $<TARGET_FILE:vigil-gateway>)
set(good ${CMAKE_CURRENT_SOURCE_DIR}/configs/gateway.yaml)
set(bad ${CMAKE_CURRENT_SOURCE_DIR}/bad_configs)
function(gw_cli name code regex)
  add_test(NAME gateway_cli_${name} COMMAND ${run} ${code} "${regex}" -- ${gw} ${ARGN})
  set_tests_properties(gateway_cli_${name} PROPERTIES LABELS "cli;gateway" TIMEOUT 60)
endfunction()
gw_cli(help 0 "usage: vigil-gateway" --help)
gw_cli(no_args 2 "--config FILE is required")
gw_cli(unknown_flag 2 "unknown option --bogus" --config ${good} --bogus)
gw_cli(bad_cycles 2 "--cycles: expected a positive integer" --config ${good} --cycles 0)
gw_cli(missing_config 2 "no_such\\.yaml" --config ${bad}/no_such.yaml)
gw_cli(yaml_syntax 2 "yaml_syntax\\.yaml:[0-9]+:" --config ${bad}/yaml_syntax.yaml)
gw_cli(unknown_key 2 "unknown_key\\.yaml:[0-9]+: fail_saf" --config ${bad}/unknown_key.yaml)
# The configured SLCAN adapter is absent on a test machine: the error names the device.
gw_cli(no_adapter 2 "controller: slcan /dev/ttyACM0" --config ${good})

find_program(VIGIL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(VIGIL_SYSTEM_PYTHON)
  add_test(NAME gateway_sigterm_last_frame_is_stop
           COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gateway_sigterm.py ${gw} ${good}
                   ${CMAKE_CURRENT_BINARY_DIR}/sigterm)
  set_tests_properties(gateway_sigterm_last_frame_is_stop PROPERTIES LABELS "cli;gateway" TIMEOUT 60)
endif()
