# The package as a downstream project sees it (ctest runs this with cmake -P):
#   MODE=find_package      cmake --install the build tree into WORK_DIR/prefix, check the layout,
#                          configure, build and run examples/ankle_strategy against it with
#                          find_package(bruce), and run the installed CLI from an unrelated folder;
#   MODE=add_subdirectory  build the same example with bruce as a subproject, and check that a
#                          subproject gets neither our tests nor -Werror, and that a copy of the
#                          sources inside another git work tree does not take that tree's version.
# Inputs: SOURCE_DIR, BUILD_DIR, WORK_DIR, MODE.
cmake_minimum_required(VERSION 3.22)
foreach(v SOURCE_DIR BUILD_DIR WORK_DIR MODE)
  if(NOT ${v})
    message(FATAL_ERROR "install_package.cmake: -D${v}=... is required")
  endif()
endforeach()

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(JOIN " " cmd ${ARGN})
    message(FATAL_ERROR "failed (${rc}): ${cmd}\n${out}\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()

function(expect_file f)
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "missing after install: ${f}")
  endif()
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(example "${SOURCE_DIR}/examples/ankle_strategy")

if(MODE STREQUAL "find_package")
  set(prefix "${WORK_DIR}/prefix")
  run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
  # The library folder the build tree installs to (GNUInstallDirs' choice there).
  file(STRINGS "${BUILD_DIR}/CMakeCache.txt" libdir REGEX "^CMAKE_INSTALL_LIBDIR:")
  string(REGEX REPLACE "^[^=]*=" "" CMAKE_INSTALL_LIBDIR "${libdir}")
  foreach(f bin/bruce ${CMAKE_INSTALL_LIBDIR}/libbruce_ode.so ${CMAKE_INSTALL_LIBDIR}/libbruce_model.a
      ${CMAKE_INSTALL_LIBDIR}/cmake/bruce/bruceConfig.cmake
      ${CMAKE_INSTALL_LIBDIR}/cmake/bruce/bruceConfigVersion.cmake
      ${CMAKE_INSTALL_LIBDIR}/cmake/bruce/bruceTargets.cmake
      include/bruce/model/plant.hpp include/bruce/control/cic.hpp include/bruce/version.hpp
      share/bruce/bruce/bruce.urdf share/bruce/bruce/plant.yaml share/bruce/configs/stand_push.yaml)
    expect_file("${prefix}/${f}")
  endforeach()
  # No SUNDIALS in the package: bruce::ode keeps it inside.
  file(READ "${prefix}/${CMAKE_INSTALL_LIBDIR}/cmake/bruce/bruceTargets.cmake" targets)
  if(targets MATCHES "SUNDIALS|sundials")
    message(FATAL_ERROR "bruceTargets.cmake names SUNDIALS: bruce::ode's linkage leaked")
  endif()
  # A version outside SameMinorVersion is refused.
  file(WRITE "${WORK_DIR}/too_new/CMakeLists.txt"
    "cmake_minimum_required(VERSION 3.22)\nproject(too_new LANGUAGES NONE)\nfind_package(bruce 9.0 QUIET)\n"
    "if(bruce_FOUND)\n  message(FATAL_ERROR \"bruce 9.0 accepted\")\nendif()\n")
  run(${CMAKE_COMMAND} -S "${WORK_DIR}/too_new" -B "${WORK_DIR}/too_new/build" "-DCMAKE_PREFIX_PATH=${prefix}")

  run(${CMAKE_COMMAND} -S "${example}" -B "${WORK_DIR}/example" "-DCMAKE_PREFIX_PATH=${prefix}"
    -DCMAKE_BUILD_TYPE=Release)
  run(${CMAKE_COMMAND} --build "${WORK_DIR}/example" -j2)
  # Run from an unrelated folder: the example takes its data from the installed share/bruce.
  file(MAKE_DIRECTORY "${WORK_DIR}/elsewhere")
  execute_process(COMMAND "${WORK_DIR}/example/ankle_strategy" WORKING_DIRECTORY "${WORK_DIR}/elsewhere"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "example: ${out}${err}")
  if(NOT rc EQUAL 0 OR NOT out MATCHES "peak CoM x excursion")
    message(FATAL_ERROR "the installed example failed (${rc}): ${out}${err}")
  endif()
  execute_process(COMMAND "${prefix}/bin/bruce" --help WORKING_DIRECTORY "${WORK_DIR}/elsewhere"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "simulate")
    message(FATAL_ERROR "the installed CLI failed (${rc}): ${out}${err}")
  endif()
  # The installed CLI's defaults (config, URDF, plant) come from the prefix's share/bruce, not from
  # the current folder or the source tree (BRUCE_DATA_DIR unset: the rule "next to the executable").
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=BRUCE_DATA_DIR
      "${prefix}/bin/bruce" simulate --out run --duration 1.6
    WORKING_DIRECTORY "${WORK_DIR}/elsewhere" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT EXISTS "${WORK_DIR}/elsewhere/run/summary.json")
    message(FATAL_ERROR "the installed `bruce simulate --out run` failed from ${WORK_DIR}/elsewhere (${rc}): ${out}${err}")
  endif()
  file(READ "${WORK_DIR}/elsewhere/run/summary.json" summary)
  string(JSON config GET "${summary}" inputs config)
  string(JSON urdf GET "${summary}" inputs urdf)
  foreach(f config urdf)
    get_filename_component(real "${${f}}" REALPATH)
    get_filename_component(real_prefix "${prefix}" REALPATH)
    string(FIND "${real}" "${real_prefix}/share/bruce/" at)
    if(NOT at EQUAL 0)
      message(FATAL_ERROR "the installed CLI read its default ${f} from ${${f}}, not from ${prefix}/share/bruce")
    endif()
  endforeach()
  # BRUCE_DATA_DIR wins over the installed data: a folder without the files is named in the error.
  file(MAKE_DIRECTORY "${WORK_DIR}/empty_data")
  execute_process(COMMAND ${CMAKE_COMMAND} -E env "BRUCE_DATA_DIR=${WORK_DIR}/empty_data"
      "${prefix}/bin/bruce" simulate --out run2
    WORKING_DIRECTORY "${WORK_DIR}/elsewhere" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 2 OR NOT err MATCHES "empty_data/configs/stand_push.yaml" OR EXISTS "${WORK_DIR}/elsewhere/run2")
    message(FATAL_ERROR "BRUCE_DATA_DIR was not honoured (${rc}): ${out}${err}")
  endif()
elseif(MODE STREQUAL "add_subdirectory")
  run(${CMAKE_COMMAND} -S "${example}" -B "${WORK_DIR}/example" "-DBRUCE_SOURCE_DIR=${SOURCE_DIR}"
    -DCMAKE_BUILD_TYPE=Release)
  file(STRINGS "${WORK_DIR}/example/CMakeCache.txt" cache REGEX "^BRUCE_(BUILD_TESTS|BUILD_BENCH|WERROR):")
  foreach(line IN LISTS cache)
    if(NOT line MATCHES "=OFF$")
      message(FATAL_ERROR "a subproject got a top-level default: ${line}")
    endif()
  endforeach()
  run(${CMAKE_COMMAND} --build "${WORK_DIR}/example" --target ankle_strategy -j2)
  run("${WORK_DIR}/example/ankle_strategy")
  message(STATUS "example: ${run_out}")
  # Our sources inside someone else's git work tree: the version must not be that tree's.
  find_program(GIT git)
  if(GIT)
    set(parent "${WORK_DIR}/parent")
    file(MAKE_DIRECTORY "${parent}")
    run(${GIT} -C "${parent}" init -q)
    run(${GIT} -C "${parent}" -c user.name=t -c user.email=t@example.invalid commit -q --allow-empty -m parent)
    file(COPY "${SOURCE_DIR}/" DESTINATION "${parent}/bruce" PATTERN ".git" EXCLUDE PATTERN "build*" EXCLUDE)
    run(${CMAKE_COMMAND} -S "${parent}/bruce" -B "${WORK_DIR}/parent-build" -DBRUCE_BUILD_TESTS=OFF
      -DBRUCE_BUILD_BENCH=OFF)
    file(READ "${WORK_DIR}/parent-build/generated/bruce/version.hpp" version)
    if(version MATCHES "\\+")
      message(FATAL_ERROR "a copy inside another work tree took its git version:\n${version}")
    endif()
  endif()
else()
  message(FATAL_ERROR "install_package.cmake: unknown MODE ${MODE}")
endif()
