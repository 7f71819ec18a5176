# Plain-Eigen types shared by model/ (producer) and control/ (consumer): no Simbody here.
add_library(bruce_common INTERFACE)
add_library(bruce::common ALIAS bruce_common)
bruce_install_library(bruce_common)
target_include_directories(bruce_common INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(bruce_common INTERFACE Eigen3::Eigen)

# Strict YAML reading for configuration files (yaml-cpp).
add_library(bruce_yaml STATIC src/yaml_reader.cpp)
add_library(bruce::yaml ALIAS bruce_yaml)
bruce_install_library(bruce_yaml)
target_include_directories(bruce_yaml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bruce_yaml PUBLIC bruce_common yaml-cpp)
bruce_warnings(bruce_yaml)
