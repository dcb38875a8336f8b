# tp-hmd-view: what the operator sees in the head-mounted display (live and head_view.mp4).
# OpenGL 3.3 core through EGL's surfaceless platform (Mesa; llvmpipe without a GPU), so it renders
# the same with and without a display; OpenCV shows the window, encodes the video, writes PNGs.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs highgui videoio)

add_library(tp_hmd_view gl_renderer.cpp head_view.cpp session_video.cpp hmd_view_node.cpp)
add_library(tp::hmd_view ALIAS tp_hmd_view)
target_include_directories(tp_hmd_view PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_hmd_view PUBLIC tp::runtime tp::remote_model tp::remote_scene tp::report tp::log
  Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
  PRIVATE OpenGL::OpenGL OpenGL::EGL)
target_compile_definitions(tp_hmd_view PRIVATE TP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(tp-hmd-view main.cpp)
target_link_libraries(tp-hmd-view PRIVATE tp::hmd_view opencv_highgui)

tp_add_gtest(hmd_view_test
  SOURCES test/head_view_test.cpp test/session_video_test.cpp
  LIBS tp::hmd_view tp_report_testing)
