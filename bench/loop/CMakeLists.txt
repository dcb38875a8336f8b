# Loop jitter benchmark (tp-bench-loop) and the timing-report helpers shared with bench/messaging.
add_library(tp_bench_loop report.cpp jitter.cpp background.cpp)
add_library(tp::bench_loop ALIAS tp_bench_loop)
target_include_directories(tp_bench_loop PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_bench_loop PUBLIC tp::runtime fmt::fmt nlohmann_json::nlohmann_json)

add_executable(tp-bench-loop main.cpp)
target_link_libraries(tp-bench-loop PRIVATE tp::bench_loop)

tp_add_gtest(bench_loop_test SOURCES test/jitter_test.cpp test/report_test.cpp LIBS tp::bench_loop)

add_test(NAME bench_loop_smoke
  COMMAND ${TP_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test/loop_smoke_test.py
          $<TARGET_FILE:tp-bench-loop>)
set_tests_properties(bench_loop_smoke PROPERTIES TIMEOUT 90)

# The runner (bench/run.sh + bench/results.py) end to end, on fractions of a second per benchmark.
add_test(NAME bench_run_smoke
  COMMAND ${TP_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test/run_smoke_test.py
          ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(bench_run_smoke PROPERTIES TIMEOUT 240)
