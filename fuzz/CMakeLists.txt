# libFuzzer harnesses (BRUCE_FUZZ=ON, clang only; preset "fuzz"). Project code is compiled with
# -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists.txt); each harness links
# libFuzzer's main. scripts/fuzz.sh runs them for a fixed budget with seeds made from data/.
# The log, compensation and run-configuration readers are compiled into their harness directly (they need neither
# Simbody nor Ceres), which keeps the sanitized build to model/ and these two files.
set(BRUCE_FUZZ_HARNESSES fuzz_log_csv fuzz_plant_yaml fuzz_config_yaml fuzz_compensation fuzz_urdf_plant)
add_executable(fuzz_log_csv fuzz_log_csv.cpp ${CMAKE_SOURCE_DIR}/identification/src/log_table.cpp)
target_include_directories(fuzz_log_csv PRIVATE ${CMAKE_SOURCE_DIR}/identification/include)
target_link_libraries(fuzz_log_csv PRIVATE bruce_common)
add_executable(fuzz_compensation fuzz_compensation.cpp ${CMAKE_SOURCE_DIR}/ilc/trainer/src/compensation_file.cpp)
target_include_directories(fuzz_compensation PRIVATE ${CMAKE_SOURCE_DIR}/ilc/trainer/include
  ${CMAKE_SOURCE_DIR}/ilc/include)
# compensation_file.hpp carries the TrialSpec with its integrator options (model/simulation.hpp);
# CompensationExport::player() builds the real-time player (bruce_ilc).
target_link_libraries(fuzz_compensation PRIVATE bruce_common bruce_model bruce_ilc nlohmann_json::nlohmann_json)
foreach(h fuzz_plant_yaml fuzz_urdf_plant)
  add_executable(${h} ${h}.cpp)
  target_link_libraries(${h} PRIVATE bruce_model)
endforeach()
# The run configuration's reader (scenario/src/config.cpp) calls into the rest of scenario/ (the
# actuator model's hip limits): the harness links the scenario library (no Ceres, no ILC).
add_executable(fuzz_config_yaml fuzz_config_yaml.cpp)
target_link_libraries(fuzz_config_yaml PRIVATE bruce_scenario)
foreach(h ${BRUCE_FUZZ_HARNESSES})
  target_link_options(${h} PRIVATE -fsanitize=fuzzer)
  bruce_warnings(${h})
endforeach()
add_custom_target(bruce_fuzz DEPENDS ${BRUCE_FUZZ_HARNESSES})
