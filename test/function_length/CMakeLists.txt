# No function outside tests is longer than a screen (60 lines as lizard counts them, docs/ARCHITECTURE.md
# "Function length"): test/function_length/check_function_length.py names each longer one.
# lizard comes from the venv (tools/tp setup pins it with the other Python packages).
execute_process(COMMAND ${TP_VENV}/bin/python -c "import lizard"
                RESULT_VARIABLE _tp_lizard_missing OUTPUT_QUIET ERROR_QUIET)
if(_tp_lizard_missing)
  message(WARNING "lizard is not installed in ${TP_VENV}: the tests functions_fit_a_screen and "
                  "functions_check_reports_a_planted_long_function fail until `tools/tp setup` installs it")
endif()
add_test(NAME functions_fit_a_screen
  COMMAND ${TP_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/check_function_length.py
          --root ${PROJECT_SOURCE_DIR} --build-dir ${CMAKE_BINARY_DIR})
# ... and the check can fail: a 61-line function planted in a scratch tree is reported, a 60-line one is not.
add_test(NAME functions_check_reports_a_planted_long_function
  COMMAND ${TP_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/check_function_length.py --self-test)
