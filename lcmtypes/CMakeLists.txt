# Message types of package `tp`: C++ headers for the build, Python package and Java jar for tools.
file(GLOB TP_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)

lcm_wrap_types(
  CPP_HEADERS tp_cpp_raw_headers
  DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/cpp-raw
  ${TP_LCM_FILES})
# The build uses hardened copies of the generated decoders (see harden_cpp.py: hostile string
# lengths and array counts are rejected instead of throwing or allocating gigabytes).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(tp_cpp_headers "")
foreach(_raw ${tp_cpp_raw_headers})
  string(REPLACE "/cpp-raw/" "/cpp/" _hardened "${_raw}")
  add_custom_command(OUTPUT ${_hardened}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/harden_cpp.py ${_raw} ${_hardened}
    DEPENDS ${_raw} ${CMAKE_CURRENT_SOURCE_DIR}/harden_cpp.py)
  list(APPEND tp_cpp_headers ${_hardened})
endforeach()
lcm_add_library(tp_lcmtypes CPP ${tp_cpp_headers})
target_include_directories(tp_lcmtypes INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/cpp>)
target_link_libraries(tp_lcmtypes INTERFACE lcm)
# lcm_coretypes.h decodes doubles/floats through int64_t/int32_t pointers: with strict aliasing GCC
# may read a decoded field's value from before the decode (seen at -O2). Every user of the types
# is built without that assumption (regression test: tools/bridge/test/lcm_decode_test.cpp).
target_compile_options(tp_lcmtypes INTERFACE -fno-strict-aliasing)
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
