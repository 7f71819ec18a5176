bruce_add_library(bruce_ilc)
target_link_libraries(bruce_ilc PUBLIC bruce_common Eigen3::Eigen)

# The trainer runs trials on the simulated robot: it needs model/ and control/, so it is a
# separate target and the core above stays Eigen-only (Simbody-free).
bruce_add_library(bruce_ilc_trainer SOURCES trainer/src INCLUDE trainer/include)
target_link_libraries(bruce_ilc_trainer PUBLIC bruce_ilc bruce_scenario bruce_model bruce_control nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt Threads::Threads)
