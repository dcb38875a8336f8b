# tp foxglove and tp log export --mcap: Python (tp_foxglove) on the official mcap and foxglove-sdk
# packages in the venv (tools/tp's ensure_venv). The tests run with the venv's Python.
set(_tp_fox_env
  "PYTHONPATH=${CMAKE_BINARY_DIR}/lcmtypes/python:${CMAKE_CURRENT_SOURCE_DIR}"
  "PATH=${CMAKE_BINARY_DIR}/bin:${TP_VENV}/bin:$ENV{PATH}"
  "TP_ROOT=${PROJECT_SOURCE_DIR}")
foreach(_t mcap_export server)
  add_test(NAME foxglove_${_t}
    COMMAND ${CMAKE_COMMAND} -E env ${_tp_fox_env}
            ${TP_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test/${_t}_test.py -v)
  set_tests_properties(foxglove_${_t} PROPERTIES TIMEOUT 180)
endforeach()
