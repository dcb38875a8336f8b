# tp_scenario: scenario files of the simulated operator (the path it walks). Read by
# tp-master-sim, which walks it, and by tp-report, which draws it.
add_library(tp_scenario scenario.cpp)
add_library(tp::scenario ALIAS tp_scenario)
target_include_directories(tp_scenario PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_scenario PUBLIC tp::config tp::geometry Eigen3::Eigen)

tp_add_gtest(scenario_test SOURCES test/scenario_test.cpp LIBS tp::scenario)
