vigil_module_tests(gateway_web DEPS vigil_gateway_web vigil_gateway_service vigil_firmware
                                    vigil_hal_simsource)

# Black-box: the command line of --web, then the real processes with a real browser.
set(run ${PROJECT_SOURCE_DIR}/tests/support/expect_run.sh)
set(gw $<TARGET_FILE:vigil-gateway>)
set(good ${PROJECT_SOURCE_DIR}/tests/gateway/service/configs/gateway.yaml)
function(web_cli name code regex)
  add_test(NAME gateway_web_cli_${name} COMMAND ${run} ${code} "${regex}" -- ${gw} ${ARGN})
  set_tests_properties(gateway_web_cli_${name} PROPERTIES LABELS "cli;gateway" TIMEOUT 60)
endfunction()
web_cli(not_loopback 2 "--web '0\\.0\\.0\\.0:8080': not a loopback address" --config ${good} --web 0.0.0.0:8080)
web_cli(bad_address 2 "--web '127\\.0\\.0\\.1': missing ':PORT'" --config ${good} --web 127.0.0.1)
web_cli(remote_needs_web 2 "--web-allow-remote needs --web" --config ${good} --web-allow-remote)
web_cli(bad_every 2 "--snapshot-every: expected a positive integer" --config ${good} --snapshot-every 0)
web_cli(help 0 "--snapshots-jsonl FILE.*\n.*--web HOST:PORT" --help)

find_program(VIGIL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(VIGIL_SYSTEM_PYTHON)
  # Skips (77) only when chromium is absent; the HTTP part has run and passed by then.
  add_test(NAME gateway_web_live_chromium
           COMMAND ${VIGIL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/web_live.py ${gw}
                   $<TARGET_FILE:vigil-cam> $<TARGET_FILE:vigil-robot-sim> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/live)
  set_tests_properties(gateway_web_live_chromium PROPERTIES LABELS "cli;gateway;browser"
                       TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endif()
