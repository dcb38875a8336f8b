add_executable(tp-estop main.cpp)
target_link_libraries(tp-estop PRIVATE tp::runtime)
