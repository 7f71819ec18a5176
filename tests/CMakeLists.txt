find_package(GTest REQUIRED)
include(GoogleTest)

# Shared helpers: paths of the bundled data and of the reference files in ../shared.
add_library(bruce_test_support INTERFACE)
target_compile_definitions(bruce_test_support INTERFACE
  BRUCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BRUCE_BINARY_DIR="${PROJECT_BINARY_DIR}")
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

# Every tests/test_*.cpp is a test binary linked against all project libraries (label "unit";
# files named test_scenario_*.cpp get the label "scenario" and are left out of the default run).
file(GLOB BRUCE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The MuJoCo peer (an independent engine on the same URDF) needs Debian's libmujoco-dev (peer/).
if(NOT BRUCE_HAVE_MUJOCO)
  list(FILTER BRUCE_TEST_SOURCES EXCLUDE REGEX "test_mujoco_peer\\.cpp$")
endif()
foreach(src ${BRUCE_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  set(label unit)
  if(name MATCHES "^test_scenario_")
    set(label scenario)
  elseif(name STREQUAL "test_cli")
    set(label cli)
  endif()
  bruce_test(${name} SOURCES ${src} LABELS ${label}
    LIBS bruce_model bruce_ode bruce_control bruce_scenario bruce_estimation bruce_ilc bruce_ilc_trainer bruce_identification bruce_campaign nlohmann_json::nlohmann_json)
endforeach()
add_dependencies(test_cli bruce)
add_dependencies(test_bad_input bruce)
# These run the CLI too.
add_dependencies(test_ilc_cli bruce)
add_dependencies(test_cli_sim_options bruce)
add_dependencies(test_scenario_ilc_pipeline bruce)
add_dependencies(test_scenario_pipeline_hardware bruce)
add_dependencies(test_manufacturer_urdf bruce)
add_dependencies(test_campaign_plan bruce)
add_dependencies(test_progress_lines bruce)
add_dependencies(test_scenario_campaign_slurm bruce)
add_dependencies(test_psc_slip_class bruce)
add_dependencies(test_scenario_psc_slip_subtick bruce)
# The collect test reads the HDF5 table back with libhdf5 itself.
target_link_libraries(test_campaign_collect PRIVATE HDF5::HDF5)

# control/ and estimation/ must build without Simbody: compile a folder's sources with only Eigen
# (and common/) on the include path.
function(bruce_builds_without_simbody folder)
  file(GLOB srcs ${CMAKE_SOURCE_DIR}/${folder}/src/*.cpp)
  add_test(NAME ${folder}_builds_without_simbody
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only
      -I${CMAKE_SOURCE_DIR}/${folder}/include -I${CMAKE_SOURCE_DIR}/common/include
      -I${CMAKE_BINARY_DIR}/generated -isystem /usr/include/eigen3 ${srcs})
  set_tests_properties(${folder}_builds_without_simbody PROPERTIES LABELS unit)
endfunction()
bruce_builds_without_simbody(control)
bruce_builds_without_simbody(estimation)

if(BRUCE_HAVE_MUJOCO)
  target_link_libraries(test_mujoco_peer PRIVATE bruce_mujoco_peer)
endif()

# The dense QP test compares against ALGLIB's minqp directly.
target_link_libraries(test_dense_qp PRIVATE ${ALGLIB_LIB})


# The package as a downstream project uses it (tests/install_package.cmake): installed into a
# temporary prefix and found by find_package (default suite, ~30 s), and as a subproject through
# add_subdirectory (scenario: it compiles the libraries the example needs a second time).
# Not in the sanitizer build: its installed static libraries carry ASan instrumentation that a
# downstream project (built without -fsanitize) cannot link.
if(NOT BRUCE_SANITIZE)
  add_test(NAME install_package_find_package
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DWORK_DIR=${PROJECT_BINARY_DIR}/install-test/find_package -DMODE=find_package
      -P ${CMAKE_CURRENT_SOURCE_DIR}/install_package.cmake)
  set_tests_properties(install_package_find_package PROPERTIES LABELS unit TIMEOUT 900)
endif()
add_test(NAME scenario_install_package_add_subdirectory
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${PROJECT_BINARY_DIR}/install-test/add_subdirectory -DMODE=add_subdirectory
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_package.cmake)
set_tests_properties(scenario_install_package_add_subdirectory PROPERTIES LABELS scenario TIMEOUT 1800)

# `bruce view` as a person sees it: replay.html in headless Chromium, Simbody's Visualizer under
# Xvfb; pixel counts on the screenshots (tests/test_scenario_view.py; exit 77 = tool missing).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  foreach(what html visualizer report)
    add_test(NAME scenario_view_${what}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_scenario_view.py $<TARGET_FILE:bruce>
        ${PROJECT_BINARY_DIR}/view-test/${what} ${what}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(scenario_view_${what} PROPERTIES LABELS scenario TIMEOUT 600 SKIP_RETURN_CODE 77)
  endforeach()
  # nan, inf, -1, 0 and 1e300 on every numeric option of every command (the options read from
  # each command's --help): exit 0/1 or exit 2 naming the option with nothing written; never a
  # crash or a hang (tests/test_scenario_option_values.py; accepted values run the command).
  add_test(NAME scenario_option_values
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_scenario_option_values.py $<TARGET_FILE:bruce>
      ${PROJECT_BINARY_DIR}/option-values-test
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(scenario_option_values PROPERTIES LABELS scenario TIMEOUT 7200)
  # scenario_view_visualizer was disabled while Debian's simbody-visualizer crashed on commands sent
  # before its window was open (model/src/visualizer.cpp now waits for it).
endif()

# model/ (the simulator) neither includes nor links estimation/ (the robot's side): the loop that
# joins them, the sensor model and RobotSensingController, is scenario/'s.
add_test(NAME model_does_not_include_estimation
  COMMAND sh -c "! grep -rln -e 'bruce/estimation' -e 'bruce_estimation' ${CMAKE_SOURCE_DIR}/model")
set_tests_properties(model_does_not_include_estimation PROPERTIES LABELS unit)
