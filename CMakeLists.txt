cmake_minimum_required(VERSION 3.22)
project(bruce_cfilcic VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Tests, benchmarks and -Werror default on only when this is the top-level project: a parent
# that add_subdirectory()s us gets the libraries and the CLI, not our test suite or our warnings
# policy (PROJECT_IS_TOP_LEVEL: CMake 3.21).
option(BRUCE_WERROR "Treat warnings on project code as errors" ${PROJECT_IS_TOP_LEVEL})
option(BRUCE_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(BRUCE_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(BRUCE_BUILD_BENCH "Build the benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(BRUCE_USE_CCACHE "Compile through ccache when it is installed" ON)
option(BRUCE_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang; preset fuzz)" OFF)
option(BRUCE_INSTALL "Generate the install rules (CLI, libraries, headers, data, bruceConfig.cmake)" ON)

if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(cmake/BruceWarnings.cmake)
include(cmake/BruceInstall.cmake)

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
if(BRUCE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "BRUCE_FUZZ needs clang (libFuzzer): use the preset fuzz")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Version string and source location recorded in every output. The git description is ours only
# when this folder is the top of its own work tree: copied into a parent's repository (or a
# release tarball inside one) it would otherwise describe the parent.
set(BRUCE_VERSION_STRING "${PROJECT_VERSION}")
execute_process(COMMAND git rev-parse --show-toplevel
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE BRUCE_GIT_TOPLEVEL
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(BRUCE_GIT_TOPLEVEL)
  get_filename_component(BRUCE_GIT_TOPLEVEL "${BRUCE_GIT_TOPLEVEL}" REALPATH)
  get_filename_component(BRUCE_REAL_SOURCE_DIR "${PROJECT_SOURCE_DIR}" REALPATH)
endif()
if(BRUCE_GIT_TOPLEVEL AND BRUCE_GIT_TOPLEVEL STREQUAL BRUCE_REAL_SOURCE_DIR)
  execute_process(COMMAND git describe --always --dirty --tags
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE BRUCE_GIT_DESCRIBE
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(BRUCE_GIT_DESCRIBE)
  set(BRUCE_VERSION_STRING "${PROJECT_VERSION}+${BRUCE_GIT_DESCRIBE}")
endif()
configure_file(common/version.hpp.in ${PROJECT_BINARY_DIR}/generated/bruce/version.hpp @ONLY)

add_subdirectory(common)
add_subdirectory(model)
add_subdirectory(control)
add_subdirectory(estimation)
add_subdirectory(scenario)
add_subdirectory(ilc)
add_subdirectory(identification)
add_subdirectory(apps)

if(BRUCE_INSTALL)
  bruce_install_package()
endif()
# A parent that add_subdirectory()s us gets what find_package(bruce) would give it.
if(NOT PROJECT_IS_TOP_LEVEL)
  set(bruce_DATA_DIR ${PROJECT_SOURCE_DIR}/data PARENT_SCOPE)
  set(bruce_EXECUTABLE $<TARGET_FILE:bruce> PARENT_SCOPE)
  set(bruce_VERSION ${PROJECT_VERSION} PARENT_SCOPE)
endif()

if(BRUCE_BUILD_TESTS OR BRUCE_BUILD_BENCH)
  add_subdirectory(peer)
endif()
if(BRUCE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BRUCE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(BRUCE_FUZZ)
  add_subdirectory(fuzz)
endif()
