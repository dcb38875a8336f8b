# tp-spy: terminal spy on LCM traffic (see tools/README.md).
add_library(tp_spy monitor.cpp)
add_library(tp::spy ALIAS tp_spy)
target_link_libraries(tp_spy PUBLIC tp::lcmreflect)

add_executable(tp-spy main.cpp)
target_link_libraries(tp-spy PRIVATE tp::spy tp::runtime)

tp_add_gtest(spy_test SOURCES test/monitor_test.cpp LIBS tp::spy tp::lcmtypes yaml-cpp)
