# The main() of every test binary (see test_main.cpp).
add_library(tp_test_main STATIC test_main.cpp)
target_link_libraries(tp_test_main PUBLIC GTest::gtest GTest::gmock)
target_compile_definitions(tp_test_main PRIVATE
  TP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TP_BINARY_DIR="${PROJECT_BINARY_DIR}" TP_VENV_DIR="${TP_VENV}")
