add_executable(tp-progress progress.cpp)
target_link_libraries(tp-progress PRIVATE tp::runtime)
