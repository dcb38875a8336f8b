add_library(tp_launch launcher.cpp)
add_library(tp::launch ALIAS tp_launch)
target_link_libraries(tp_launch PUBLIC tp::runtime)
add_executable(tp-launch main.cpp)
target_link_libraries(tp-launch PRIVATE tp::launch)

tp_add_gtest(launch_test SOURCES test/launch_test.cpp LIBS tp::launch)
