# End to end: the haptic round trip of a running stack (tp-bench-e2e).
add_library(tp_bench_trace trace.cpp)
target_include_directories(tp_bench_trace PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_bench_trace PUBLIC tp::bench_loop)

add_executable(tp-bench-e2e main.cpp)
target_link_libraries(tp-bench-e2e PRIVATE tp_bench_trace tp::runtime tp::lcmtypes)

tp_add_gtest(bench_e2e_test SOURCES test/trace_test.cpp LIBS tp_bench_trace)

add_test(NAME bench_e2e_smoke
  COMMAND ${TP_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test/e2e_smoke_test.py
          $<TARGET_FILE:tp-bench-e2e>)
set_tests_properties(bench_e2e_smoke PROPERTIES TIMEOUT 90
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/lcmtypes/python")
