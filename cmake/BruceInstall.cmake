# Install and export rules: `cmake --install BUILD [--prefix P]` puts the `bruce` CLI in P/bin,
# the libraries in P/lib, their headers in P/include, the bundled data in P/share/bruce and a
# relocatable package (bruceConfig.cmake, its version file and the exported targets bruce::model,
# bruce::control, ...) in P/lib/cmake/bruce, so that a downstream project writes
#
#   find_package(bruce 0.1 REQUIRED)
#   target_link_libraries(app PRIVATE bruce::model bruce::control)
#
# A library joins the package with one line after its add_library() (anywhere in its
# CMakeLists.txt):
#
#   bruce_install_library(bruce_scenario)      # exported as bruce::scenario
#
# Its public include directories under the source or build tree are installed (every .hpp / .h)
# and rewritten into $<BUILD_INTERFACE:...> + $<INSTALL_INTERFACE:include> when the package is
# generated (bruce_install_package(), at the end of the top-level CMakeLists.txt), so the
# library's own target_include_directories() stays as it is.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(BRUCE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/bruce CACHE STRING
  "Where bruceConfig.cmake is installed (relative to the prefix)")
set(BRUCE_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/bruce CACHE STRING
  "Where the bundled data (URDF, plant files, configs, sample logs) is installed")

function(bruce_install_library target)
  cmake_parse_arguments(A "" "EXPORT_NAME" "" ${ARGN})
  if(NOT A_EXPORT_NAME)
    string(REGEX REPLACE "^bruce_" "" A_EXPORT_NAME ${target})
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${A_EXPORT_NAME})
  set_property(GLOBAL APPEND PROPERTY BRUCE_INSTALLED_LIBRARIES ${target})
endfunction()

# Wraps the source/build-tree include directories of `target` for export and installs them.
function(_bruce_export_includes target)
  get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT dirs)
    return()
  endif()
  set(wrapped)
  foreach(d IN LISTS dirs)
    if(d MATCHES "^\\$<" OR NOT IS_ABSOLUTE "${d}")
      list(APPEND wrapped "${d}")
      continue()
    endif()
    string(FIND "${d}" "${PROJECT_SOURCE_DIR}/" in_src)
    string(FIND "${d}" "${PROJECT_BINARY_DIR}/" in_bin)
    if(in_src EQUAL 0 OR in_bin EQUAL 0)
      list(APPEND wrapped "$<BUILD_INTERFACE:${d}>")
      install(DIRECTORY ${d}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT bruce_development
        FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
    else()
      list(APPEND wrapped "${d}")  # a system directory: keep as is
    endif()
  endforeach()
  list(APPEND wrapped "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  list(REMOVE_DUPLICATES wrapped)
  set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${wrapped}")
endfunction()

function(bruce_install_package)
  get_property(libs GLOBAL PROPERTY BRUCE_INSTALLED_LIBRARIES)
  foreach(t IN LISTS libs)
    _bruce_export_includes(${t})
  endforeach()
  install(TARGETS ${libs} EXPORT bruceTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT bruce_development
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT bruce_runtime
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT bruce_runtime)
  install(EXPORT bruceTargets NAMESPACE bruce:: DESTINATION ${BRUCE_INSTALL_CMAKEDIR}
    COMPONENT bruce_development)

  # The CLI finds libbruce_ode.so next door, wherever the prefix is moved.
  set_target_properties(bruce PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  install(TARGETS bruce RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT bruce_runtime)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${BRUCE_INSTALL_DATADIR}
    COMPONENT bruce_runtime)
  install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/bruce_export.py
    DESTINATION ${CMAKE_INSTALL_DATADIR}/bruce/scripts COMPONENT bruce_runtime OPTIONAL)

  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/bruceConfig.cmake.in
    ${PROJECT_BINARY_DIR}/package/bruceConfig.cmake
    INSTALL_DESTINATION ${BRUCE_INSTALL_CMAKEDIR}
    PATH_VARS BRUCE_INSTALL_DATADIR CMAKE_INSTALL_BINDIR)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/bruceConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/package/bruceConfig.cmake
    ${PROJECT_BINARY_DIR}/package/bruceConfigVersion.cmake
    DESTINATION ${BRUCE_INSTALL_CMAKEDIR} COMPONENT bruce_development)
endfunction()

# bruce_add_library(<target> [SOURCES <dir>] [INCLUDE <dir>]): a static library of every
# <dir>/*.cpp (default src/, so parallel work adds files without editing a list) with <dir>
# (default include/) as its public include folder, the alias bruce::<name> (<target> without
# "bruce_"), installed and exported, and the project's warnings. Its dependencies: the caller's
# target_link_libraries.
function(bruce_add_library target)
  cmake_parse_arguments(A "" "SOURCES;INCLUDE" "" ${ARGN})
  if(NOT A_SOURCES)
    set(A_SOURCES src)
  endif()
  if(NOT A_INCLUDE)
    set(A_INCLUDE include)
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${A_SOURCES}/*.cpp)
  add_library(${target} STATIC ${sources})
  string(REGEX REPLACE "^bruce_" "" name ${target})
  add_library(bruce::${name} ALIAS ${target})
  bruce_install_library(${target})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${A_INCLUDE})
  bruce_warnings(${target})
endfunction()
