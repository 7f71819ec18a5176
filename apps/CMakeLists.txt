add_executable(bruce bruce/main.cpp bruce/output.cpp bruce/cmd_simulate.cpp bruce/cmd_inspect.cpp)
target_include_directories(bruce PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bruce PRIVATE bruce_model bruce_control bruce_ilc bruce_identification
  CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
set_target_properties(bruce PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
bruce_warnings(bruce)
