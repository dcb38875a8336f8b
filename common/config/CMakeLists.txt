# tp_config: YAML configuration into plain structs (ConfigNode), config paths, Eigen vectors and
# poses, stack files. Knows no model: the maths below it stays free of YAML.
add_library(tp_config config.cpp eigen_config.cpp stack.cpp)
add_library(tp::config ALIAS tp_config)
target_include_directories(tp_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_config PUBLIC yaml-cpp Eigen3::Eigen)

# tp_model_config: the models of common/kinematics and common/platform from config files.
add_library(tp_model_config model_config.cpp)
add_library(tp::model_config ALIAS tp_model_config)
target_include_directories(tp_model_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_model_config PUBLIC tp::config tp::kinematics tp::platform_math)

tp_add_gtest(config_test
  SOURCES test/config_test.cpp test/eigen_config_test.cpp test/model_config_test.cpp
  LIBS tp::model_config)
