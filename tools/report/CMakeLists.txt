# tp-report: evaluation of recorded sessions (report.json, summary table, PNG pictures) and the live view.
add_library(tp_report
  json.cpp session.cpp metrics.cpp fidelity.cpp passivity.cpp scenario.cpp report.cpp html.cpp draw.cpp pictures.cpp live.cpp)
add_library(tp::report ALIAS tp_report)
target_include_directories(tp_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_report PUBLIC tp::runtime tp::model_config tp::remote_model tp::scenario Eigen3::Eigen yaml-cpp
  nlohmann_json::nlohmann_json
  opencv_core opencv_imgproc opencv_imgcodecs opencv_highgui)

add_executable(tp-report main.cpp)
target_link_libraries(tp-report PRIVATE tp::report tp::hmd_view)  # --video

add_subdirectory(test)
