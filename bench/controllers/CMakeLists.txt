# One cycle of each controller and one physics step of the remote simulation (bench_controllers).
add_executable(bench_controllers controllers_bench.cpp)
target_link_libraries(bench_controllers PRIVATE
  tp::haptic_arm tp::arm_sim tp::kinematics tp::platform tp::remote_model tp::remote_sim tp::tdpa
  benchmark::benchmark)
target_compile_definitions(bench_controllers PRIVATE TP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_test(NAME bench_controllers_smoke
  COMMAND ${TP_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test/controllers_smoke_test.py
          $<TARGET_FILE:bench_controllers>)
set_tests_properties(bench_controllers_smoke PROPERTIES TIMEOUT 90
  ENVIRONMENT "TP_ROOT=${PROJECT_SOURCE_DIR}")
