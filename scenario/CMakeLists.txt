# The scenario layer: "a run" (its configuration, the controller by name, the settled snapshot, the
# fall rule, the audited PSC run). Above model/ and control/ (it may include both; neither includes
# it); the CLI, the ILC trainer and the identification recorder build their runs on it.
file(GLOB BRUCE_SCENARIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(bruce_scenario STATIC ${BRUCE_SCENARIO_SOURCES})
add_library(bruce::scenario ALIAS bruce_scenario)
bruce_install_library(bruce_scenario)
target_include_directories(bruce_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bruce_scenario PUBLIC bruce_model bruce_control bruce_estimation bruce_common bruce_yaml Eigen3::Eigen)
bruce_warnings(bruce_scenario)
