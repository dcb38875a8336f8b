add_library(tp_kinematics vishard7.cpp mounting.cpp)
add_library(tp::kinematics ALIAS tp_kinematics)
target_include_directories(tp_kinematics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_kinematics PUBLIC tp::geometry Eigen3::Eigen)

tp_add_gtest(kinematics_test
  SOURCES test/vishard7_test.cpp
  LIBS tp::kinematics tp::model_config)
