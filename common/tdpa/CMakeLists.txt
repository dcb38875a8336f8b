add_library(tp_tdpa tdpa.cpp)
add_library(tp::tdpa ALIAS tp_tdpa)
target_include_directories(tp_tdpa PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_tdpa PUBLIC Eigen3::Eigen)

tp_add_gtest(tdpa_test SOURCES test/tdpa_test.cpp test/delayed_wall_test.cpp LIBS tp::tdpa)
