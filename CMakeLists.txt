cmake_minimum_required(VERSION 3.22)
project(bruce_cfilcic VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(BRUCE_WERROR "Treat warnings on project code as errors" ON)
option(BRUCE_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(BRUCE_BUILD_TESTS "Build the test suite" ON)
option(BRUCE_BUILD_BENCH "Build the benchmark programs" ON)
option(BRUCE_USE_CCACHE "Compile through ccache when it is installed" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(cmake/BruceWarnings.cmake)

if(BRUCE_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(BRUCE_CCACHE ccache)
  if(BRUCE_CCACHE)
    set(CMAKE_C_COMPILER_LAUNCHER ${BRUCE_CCACHE})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${BRUCE_CCACHE})
  endif()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Simbody REQUIRED)
find_package(SUNDIALS 6 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

if(BRUCE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Version string and source location recorded in every output.
set(BRUCE_VERSION_STRING "${PROJECT_VERSION}")
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE BRUCE_GIT_DESCRIBE
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(BRUCE_GIT_DESCRIBE)
  set(BRUCE_VERSION_STRING "${PROJECT_VERSION}+${BRUCE_GIT_DESCRIBE}")
endif()
configure_file(common/version.hpp.in ${CMAKE_BINARY_DIR}/generated/bruce/version.hpp @ONLY)

add_subdirectory(common)
add_subdirectory(model)
add_subdirectory(control)
add_subdirectory(scenario)
add_subdirectory(ilc)
add_subdirectory(identification)
add_subdirectory(apps)

if(BRUCE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BRUCE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
