find_package(GTest REQUIRED)
include(GoogleTest)

# Shared helpers: paths of the bundled data and of the reference files in ../shared.
add_library(bruce_test_support INTERFACE)
target_compile_definitions(bruce_test_support INTERFACE
  BRUCE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BRUCE_BINARY_DIR="${CMAKE_BINARY_DIR}")
target_include_directories(bruce_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

function(bruce_test name)
  cmake_parse_arguments(T "" "LABELS;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE bruce_test_support ${T_LIBS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib"
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  bruce_warnings(${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT} DISCOVERY_TIMEOUT 60)
endfunction()

bruce_test(test_model SOURCES test_model.cpp LIBS bruce_model LABELS unit)
bruce_test(test_dynamics SOURCES test_dynamics.cpp LIBS bruce_model LABELS unit)
bruce_test(test_integrators SOURCES test_integrators.cpp LIBS bruce_model bruce_control LABELS unit)
bruce_test(test_standing SOURCES test_standing.cpp LIBS bruce_model bruce_control LABELS unit)
bruce_test(test_inputs SOURCES test_inputs.cpp LIBS bruce_model bruce_identification LABELS unit)
bruce_test(test_control SOURCES test_control.cpp LIBS bruce_control bruce_ilc LABELS unit)
bruce_test(test_cli SOURCES test_cli.cpp LIBS nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(test_cli bruce)

# control/ must build without Simbody: compile its sources with only Eigen on the include path.
add_test(NAME control_builds_without_simbody
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only
    -I${CMAKE_SOURCE_DIR}/control/include -I${CMAKE_SOURCE_DIR}/common/include
    -I${CMAKE_BINARY_DIR}/generated -isystem /usr/include/eigen3
    ${CMAKE_SOURCE_DIR}/control/src/joint_pd.cpp)
set_tests_properties(control_builds_without_simbody PROPERTIES LABELS unit)
