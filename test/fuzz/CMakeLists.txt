# Fuzz targets (see docs/fuzzing.md). With -DTP_FUZZ=ON and clang they are libFuzzer binaries
# (ASan + UBSan, `tools/tp fuzz`); in the regular build each one replays its corpus and a fixed-seed
# mutation smoke as a ctest (every crash ever found is kept in corpus/<name>/ as a regression input).
add_custom_target(tp_fuzzers)
function(tp_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  if(TP_FUZZ)
    add_executable(fuzz_${name} ${F_SOURCES})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${name} ${F_SOURCES} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/replay_main.cpp)
    add_test(NAME fuzz_regression.${name}
      COMMAND fuzz_${name} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/corpus/${name})
    set_tests_properties(fuzz_regression.${name} PROPERTIES TIMEOUT 120)
  endif()
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(tp_fuzzers fuzz_${name})
endfunction()

tp_add_fuzzer(lcm_decode SOURCES fuzz_lcm_decode.cpp LIBS tp::lcmtypes)
tp_add_fuzzer(config SOURCES fuzz_config.cpp LIBS tp::runtime)
tp_add_fuzzer(dtrack SOURCES fuzz_dtrack.cpp LIBS tp::dtrack)
tp_add_fuzzer(can SOURCES fuzz_can.cpp LIBS tp::can)
tp_add_fuzzer(bridge_datagram SOURCES fuzz_bridge_datagram.cpp LIBS tp::bridge)
tp_add_fuzzer(secure_link SOURCES fuzz_secure_link.cpp LIBS tp::bridge)
tp_add_fuzzer(lcm_datagram SOURCES fuzz_lcm_datagram.cpp LIBS tp::runtime)
tp_add_fuzzer(log_reader SOURCES fuzz_log_reader.cpp LIBS tp::log)
tp_add_fuzzer(lcmreflect SOURCES fuzz_lcmreflect.cpp LIBS tp::lcmreflect)
