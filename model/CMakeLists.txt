add_subdirectory(ode)

add_library(bruce_model STATIC
  src/plant_params.cpp src/plant_build.cpp src/plant_forces.cpp src/plant_state.cpp src/plant_jacobian.cpp src/plant_aba.cpp
  src/plant_observe.cpp src/simulation.cpp src/dissipation.cpp src/urdf_checks.cpp src/plant_tree.cpp
  src/actuator_model.cpp src/sensing_params.cpp src/visualizer.cpp)
add_library(bruce::model ALIAS bruce_model)
bruce_install_library(bruce_model)
target_include_directories(bruce_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Simbody headers stay private to model/ (the public headers carry no Simbody types).
target_link_libraries(bruce_model
  PUBLIC bruce_common bruce_yaml bruce_ode Eigen3::Eigen
  PRIVATE SimTKsimbody SimTKmath SimTKcommon urdfdom::urdfdom_model)
bruce_warnings(bruce_model)
bruce_simbody_flags(bruce_model)
