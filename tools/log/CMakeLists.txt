# tp-log: record, replay, inspect and export sessions (see tools/README.md).
add_library(tp_log log_io.cpp session.cpp recorder.cpp info.cpp export.cpp replay.cpp)
add_library(tp::log ALIAS tp_log)
target_link_libraries(tp_log PUBLIC tp::lcmreflect tp::runtime tp::config tp::lcmtypes lcm yaml-cpp)
target_compile_definitions(tp_log PRIVATE TP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(tp-log main.cpp)
target_link_libraries(tp-log PRIVATE tp::log tp::runtime)

tp_add_gtest(log_test SOURCES test/log_test.cpp LIBS tp::log tp::lcmtypes)
