# The layers of docs/ARCHITECTURE.md hold: every #include and every tp:: link of a module is an
# allowed edge (test/layers/check_layers.py names the file, the include and the rule otherwise).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layers_hold
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --root ${PROJECT_SOURCE_DIR})
# ... and the check can fail: one planted violation per rule in a scratch tree, each reported.
add_test(NAME layers_check_reports_each_planted_violation
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --self-test)
