# Every apps/bruce/*.cpp is part of the CLI; subcommands register themselves (commands.hpp).
file(GLOB BRUCE_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bruce/*.cpp)
add_executable(bruce ${BRUCE_APP_SOURCES})
target_include_directories(bruce PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bruce PRIVATE bruce_campaign bruce_scenario bruce_model bruce_control bruce_ilc bruce_ilc_trainer bruce_identification
  CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt urdfdom::urdfdom_model)
set_target_properties(bruce PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
bruce_warnings(bruce)
