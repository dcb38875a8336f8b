cmake_minimum_required(VERSION 3.22)
project(tp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(TP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TP_WERROR "Treat warnings as errors" OFF)
option(TP_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(TP_FUZZ "Build libFuzzer targets (needs clang)" OFF)
set(TP_VENV "${CMAKE_SOURCE_DIR}/.venv" CACHE PATH "virtual environment that holds lcm")

add_compile_options(-Wall -Wextra)
if(TP_WERROR)
  add_compile_options(-Werror)
endif()
if(TP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(lcm 1.5.3 CONFIG REQUIRED)
include(${LCM_USE_FILE})
find_package(Java COMPONENTS Development)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(Bullet REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs highgui)
find_package(assimp REQUIRED)
find_package(benchmark REQUIRED)

# Where lcm's shared library lives (inside the venv's wheel); baked into RPATH so programs run anywhere.
get_target_property(TP_LCM_LIB lcm IMPORTED_LOCATION_RELEASE)
get_filename_component(TP_LCM_LIBDIR "${TP_LCM_LIB}" DIRECTORY)
set(CMAKE_BUILD_RPATH "${TP_LCM_LIBDIR}")
set(CMAKE_INSTALL_RPATH "${TP_LCM_LIBDIR}")

enable_testing()
include(GoogleTest)

# Every test program gets the environment a user's shell gets from `tools/tp`.
set(TP_TEST_ENV
  "PATH=${CMAKE_BINARY_DIR}/bin:${TP_VENV}/bin:$ENV{PATH}"
  "PYTHONPATH=${CMAKE_BINARY_DIR}/lcmtypes/python"
  "CLASSPATH=${CMAKE_BINARY_DIR}/lcmtypes/tp_lcmtypes.jar"
  "TP_ROOT=${CMAKE_SOURCE_DIR}"
  "TP_BUILD=${CMAKE_BINARY_DIR}")

# tp_add_gtest(NAME SOURCES... LIBS ...): one gtest executable, tests discovered into ctest.
function(tp_add_gtest name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30
    PROPERTIES ENVIRONMENT "${TP_TEST_ENV}" TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
endfunction()

add_subdirectory(lcmtypes)
add_subdirectory(common)
add_subdirectory(master)
add_subdirectory(teleoperator)
add_subdirectory(tools)
add_subdirectory(test)
if(TP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
