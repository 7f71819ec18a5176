# libFuzzer harnesses (BRUCE_FUZZ=ON, clang only; preset "fuzz"). The project libraries are built
# with -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists.txt); each harness links
# libFuzzer's main. scripts/fuzz.sh runs them for a fixed budget with seeds made from data/.
set(BRUCE_FUZZ_HARNESSES fuzz_log_csv fuzz_plant_yaml fuzz_config_yaml fuzz_compensation fuzz_urdf_plant)
foreach(h ${BRUCE_FUZZ_HARNESSES})
  add_executable(${h} ${h}.cpp)
  target_link_options(${h} PRIVATE -fsanitize=fuzzer)
  bruce_warnings(${h})
endforeach()
target_link_libraries(fuzz_log_csv PRIVATE bruce_identification)
target_link_libraries(fuzz_plant_yaml PRIVATE bruce_model)
target_link_libraries(fuzz_config_yaml PRIVATE bruce_model)
target_link_libraries(fuzz_compensation PRIVATE bruce_ilc_trainer)
target_link_libraries(fuzz_urdf_plant PRIVATE bruce_model)
add_custom_target(bruce_fuzz DEPENDS ${BRUCE_FUZZ_HARNESSES})
