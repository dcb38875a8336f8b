# tp-tracking: ART DTrack receiver -> TRACKING_OPERATOR / TRACKING_PLATFORM / TRACKING_BODIES.
add_library(tp_tracking tracking.cpp tracking_node.cpp)
add_library(tp::tracking ALIAS tp_tracking)
target_include_directories(tp_tracking PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_tracking PUBLIC tp::dtrack tp::config tp::runtime tp::geometry)

add_executable(tp-tracking main.cpp)
target_link_libraries(tp-tracking PRIVATE tp::tracking)

tp_add_gtest(tracking_test SOURCES test/tracking_test.cpp LIBS tp::tracking)
