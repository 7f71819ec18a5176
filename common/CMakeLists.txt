# Plain-Eigen types shared by model/ (producer) and control/ (consumer): no Simbody here.
add_library(bruce_common INTERFACE)
add_library(bruce::common ALIAS bruce_common)
bruce_install_library(bruce_common)
target_include_directories(bruce_common INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(bruce_common INTERFACE Eigen3::Eigen)

# Strict YAML reading for configuration files (yaml-cpp).
# And where the bundled data is found (bruce/common/data_paths.hpp): the install layout and this
# build tree are compiled into data_paths.cpp alone.
add_library(bruce_yaml STATIC src/yaml_reader.cpp src/data_paths.cpp)
file(RELATIVE_PATH _bruce_data_from_bindir ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
  ${CMAKE_INSTALL_PREFIX}/${BRUCE_INSTALL_DATADIR})
set_source_files_properties(src/data_paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "BRUCE_DATA_FROM_BINDIR=\"${_bruce_data_from_bindir}\";BRUCE_SOURCE_DATA_DIR=\"${PROJECT_SOURCE_DIR}/data\";BRUCE_BUILD_DIR=\"${PROJECT_BINARY_DIR}\";BRUCE_PREFIX_DATA_DIR=\"${CMAKE_INSTALL_PREFIX}/${BRUCE_INSTALL_DATADIR}\"")
add_library(bruce::yaml ALIAS bruce_yaml)
bruce_install_library(bruce_yaml)
target_include_directories(bruce_yaml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bruce_yaml PUBLIC bruce_common yaml-cpp)
bruce_warnings(bruce_yaml)
