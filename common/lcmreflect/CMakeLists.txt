# tp_lcmreflect: schema-driven decoding of LCM messages (see schema.hpp for why), shared by
# tp-spy, tp-log and tp-report.
file(GLOB _tp_lcm_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lcmtypes/*.lcm)
set(_builtin ${CMAKE_CURRENT_BINARY_DIR}/builtin_types.cpp)
add_custom_command(
  OUTPUT ${_builtin}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_builtin} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/lcmtypes
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_lcm.cmake
  DEPENDS ${_tp_lcm_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_lcm.cmake
  COMMENT "Embedding lcmtypes/*.lcm for tp_lcmreflect")

add_library(tp_lcmreflect schema.cpp value.cpp format.cpp stream.cpp ${_builtin})
add_library(tp::lcmreflect ALIAS tp_lcmreflect)
target_include_directories(tp_lcmreflect PUBLIC ${PROJECT_SOURCE_DIR})

# The test checks every .lcm type against lcm-gen's C++ code: list them for it.
set(_types_inc ${CMAKE_CURRENT_BINARY_DIR}/test_all_types.inc)
set(_includes "")
set(_lines "")
foreach(_f ${_tp_lcm_files})
  get_filename_component(_n ${_f} NAME_WE)
  string(APPEND _includes "#include \"tp/${_n}.hpp\"\n")
  string(APPEND _lines "TP_TYPE(${_n})\n")
endforeach()
set(_lines "#ifdef TP_INCLUDE_TYPES\n${_includes}#else\n${_lines}#endif\n")
file(WRITE ${_types_inc}.tmp "${_lines}")
file(COPY_FILE ${_types_inc}.tmp ${_types_inc} ONLY_IF_DIFFERENT)

tp_add_gtest(lcmreflect_test
  SOURCES test/schema_test.cpp test/value_test.cpp
  LIBS tp::lcmreflect tp::lcmtypes yaml-cpp)
target_include_directories(lcmreflect_test PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
