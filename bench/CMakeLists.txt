# Benchmark programs (not tests): each run takes minutes and prints a report. BENCHMARKS.md says
# how to run them and records the figures of one run.
add_executable(bench_integrators bench_integrators.cpp)
target_link_libraries(bench_integrators PRIVATE bruce_scenario bruce_model bruce_control bruce_common
  CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
set_target_properties(bench_integrators PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
bruce_warnings(bench_integrators)

# One CF-CIC control step (target: median <= 20 us).
add_executable(bench_control bench_control.cpp)
target_link_libraries(bench_control PRIVATE bruce_scenario bruce_model bruce_control bruce_common)
set_target_properties(bench_control PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
bruce_warnings(bench_control)

# One QP control step (target: median <= 500 us).
add_executable(bench_qp bench_qp.cpp)
target_link_libraries(bench_qp PRIVATE bruce_scenario bruce_model bruce_control bruce_common)
set_target_properties(bench_qp PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
bruce_warnings(bench_qp)

# Identification of 10 joints x 60 s (target: <= 10 s wall), against 1 thread and a single pass.
add_executable(bench_identify bench_identify.cpp)
target_link_libraries(bench_identify PRIVATE bruce_identification bruce_model)
target_include_directories(bench_identify PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(bench_identify PRIVATE BRUCE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BRUCE_BINARY_DIR="${CMAKE_BINARY_DIR}")
set_target_properties(bench_identify PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
bruce_warnings(bench_identify)
# The cost of the Lyapunov audit of `bruce verify` (Google Benchmark; target: audited run <= 2 x plain).
find_package(benchmark REQUIRED)
add_executable(bench_verify bench_verify.cpp)
target_link_libraries(bench_verify PRIVATE bruce_scenario bruce_model bruce_control bruce_common benchmark::benchmark)
set_target_properties(bench_verify PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
bruce_warnings(bench_verify)

# Robot sensing: sensor model and state estimator cost (targets: <= 5 us, <= 20 us median) and
# the estimator's open-loop accuracy beside the oracle loop.
add_executable(bench_estimation bench_estimation.cpp)
target_link_libraries(bench_estimation PRIVATE bruce_scenario bruce_model bruce_control bruce_estimation bruce_common)
set_target_properties(bench_estimation PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
bruce_warnings(bench_estimation)
# bench_control, bench_qp and bench_verify start from the tests' standing robot (tests/fixtures.hpp).
foreach(b bench_control bench_qp bench_verify)
  target_include_directories(${b} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(${b} PRIVATE BRUCE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BRUCE_BINARY_DIR="${CMAKE_BINARY_DIR}")
endforeach()

# The peer a user would pick instead: MuJoCo's integrators on the standard trial (peer/; built when
# Debian's libmujoco-dev is present).
if(BRUCE_HAVE_MUJOCO)
  add_executable(bench_vs_mujoco bench_vs_mujoco.cpp)
  target_link_libraries(bench_vs_mujoco PRIVATE bruce_mujoco_peer bruce_model bruce_common CLI11::CLI11
    nlohmann_json::nlohmann_json fmt::fmt)
  set_target_properties(bench_vs_mujoco PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
  bruce_warnings(bench_vs_mujoco)
endif()

# PETSc's TSROSW (the same Rang-Angermann ROS34PW2) beside the project's own (issue 18): built when
# PETSc is present (Debian's libpetsc-real-dev comes with libsundials-dev).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(PETSC QUIET IMPORTED_TARGET PETSc)
  pkg_check_modules(OMPI QUIET IMPORTED_TARGET ompi)
endif()
if(PETSC_FOUND)
  add_executable(bench_petsc_rosw bench_petsc_rosw.cpp)
  target_link_libraries(bench_petsc_rosw PRIVATE bruce_scenario bruce_model bruce_control bruce_common
    PkgConfig::PETSC fmt::fmt)
  if(OMPI_FOUND)
    target_link_libraries(bench_petsc_rosw PRIVATE PkgConfig::OMPI)
  endif()
  set_target_properties(bench_petsc_rosw PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
  bruce_warnings(bench_petsc_rosw)
endif()
