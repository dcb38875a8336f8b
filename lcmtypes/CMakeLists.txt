# Message types of package `tp`: C++ headers for the build, Python package and Java jar for tools.
file(GLOB TP_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)

lcm_wrap_types(
  CPP_HEADERS tp_cpp_headers
  DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/cpp
  ${TP_LCM_FILES})
lcm_add_library(tp_lcmtypes CPP ${tp_cpp_headers})
target_include_directories(tp_lcmtypes INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/cpp>)
target_link_libraries(tp_lcmtypes INTERFACE lcm)
add_library(tp::lcmtypes ALIAS tp_lcmtypes)

lcm_wrap_types(
  PYTHON_SOURCES tp_python_sources
  DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/python
  ${TP_LCM_FILES})
add_custom_target(tp_lcmtypes_python ALL DEPENDS ${tp_python_sources})

if(Java_FOUND)
  include(UseJava)
  lcm_wrap_types(
    JAVA_SOURCES tp_java_sources
    DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/java
    ${TP_LCM_FILES})
  get_target_property(TP_LCM_JAR lcm-java JAR_FILE)
  add_jar(tp_lcmtypes_jar
    OUTPUT_NAME tp_lcmtypes
    SOURCES ${tp_java_sources}
    INCLUDE_JARS ${TP_LCM_JAR}
    OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
else()
  message(WARNING "No JDK found: lcm-spy will not decode tp messages (install default-jdk-headless)")
endif()
