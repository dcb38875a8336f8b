# Two-process one-way latency: our LCM layer vs raw LCM vs raw UDP (tp-bench-messaging).
add_library(tp_bench_latency latency.cpp)
target_include_directories(tp_bench_latency PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_bench_latency PUBLIC tp::bench_loop)

add_executable(tp-bench-messaging main.cpp)
target_link_libraries(tp-bench-messaging PRIVATE tp_bench_latency tp::bench_samples tp::runtime)

tp_add_gtest(bench_messaging_test SOURCES test/latency_test.cpp LIBS tp_bench_latency)

add_test(NAME bench_messaging_smoke
  COMMAND ${TP_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test/messaging_smoke_test.py
          $<TARGET_FILE:tp-bench-messaging>)
set_tests_properties(bench_messaging_smoke PROPERTIES TIMEOUT 90
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/lcmtypes/python")
