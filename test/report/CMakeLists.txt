# tp-report as a program, on synthetic sessions with known answers.
tp_add_gtest(report_cli_test
  SOURCES report_cli_test.cpp
  LIBS tp_report_testing
  TIMEOUT 180)
add_dependencies(report_cli_test tp-report)
