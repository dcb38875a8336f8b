# Test helper: writes synthetic LCM logs whose report is known analytically.
add_library(tp_report_testing synthetic_log.cpp)
target_link_libraries(tp_report_testing PUBLIC tp::report)

tp_add_gtest(report_test
  SOURCES json_test.cpp metrics_test.cpp report_test.cpp draw_test.cpp live_test.cpp html_test.cpp passivity_test.cpp fidelity_test.cpp
  LIBS tp_report_testing)
