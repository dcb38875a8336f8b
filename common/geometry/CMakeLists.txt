add_library(tp_geometry INTERFACE)
add_library(tp::geometry ALIAS tp_geometry)
target_include_directories(tp_geometry INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_geometry INTERFACE Eigen3::Eigen)
