# tp-master-sim: everything physical on the operator side (operator, ViSHaRD7 arms, wheel modules,
# tracker) at 1 kHz.
add_library(tp_master_sim walk.cpp operator_model.cpp tracker_sim.cpp master_sim.cpp)
add_library(tp::master_sim ALIAS tp_master_sim)
target_include_directories(tp_master_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_master_sim PUBLIC tp::scenario tp::runtime tp::geometry tp::dtrack tp::config
  tp::model_config tp::arm_sim tp::wheel_sim tp::can tp::platform_math)

add_executable(tp-master-sim main.cpp)
target_link_libraries(tp-master-sim PRIVATE tp::master_sim)

tp_add_gtest(master_sim_test
  SOURCES test/walk_test.cpp test/operator_model_test.cpp
          test/tracker_sim_test.cpp test/master_sim_test.cpp
  LIBS tp::master_sim tp::tracking)

# Without the operator-side controllers the handles never follow, so the operator waits forever:
# --max-duration must end the process (a scenario that cannot be finished must not hang the stack).
add_test(NAME master_sim_gives_up_after_max_duration
  COMMAND ${CMAKE_COMMAND} -E env "TP_LCM_URL=udpm://239.255.76.67:7759?ttl=0"
          $<TARGET_FILE:tp-master-sim> --config ${PROJECT_SOURCE_DIR}/config/master_sim.yaml
          --scenario ${PROJECT_SOURCE_DIR}/config/scenarios/short_straight.yaml --exit-when-done
          --max-duration 3 --dtrack-port 5999)
set_tests_properties(master_sim_gives_up_after_max_duration PROPERTIES TIMEOUT 30)
