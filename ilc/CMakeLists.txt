file(GLOB BRUCE_ILC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(bruce_ilc STATIC ${BRUCE_ILC_SOURCES})
add_library(bruce::ilc ALIAS bruce_ilc)
target_include_directories(bruce_ilc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bruce_ilc PUBLIC bruce_common Eigen3::Eigen)
bruce_warnings(bruce_ilc)

# The trainer runs trials on the simulated robot: it needs model/ and control/, so it is a
# separate target and the core above stays Eigen-only (Simbody-free).
file(GLOB BRUCE_ILC_TRAINER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/trainer/src/*.cpp)
add_library(bruce_ilc_trainer STATIC ${BRUCE_ILC_TRAINER_SOURCES})
add_library(bruce::ilc_trainer ALIAS bruce_ilc_trainer)
target_include_directories(bruce_ilc_trainer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/trainer/include)
target_link_libraries(bruce_ilc_trainer PUBLIC bruce_ilc bruce_scenario bruce_model bruce_control nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt)
bruce_warnings(bruce_ilc_trainer)
