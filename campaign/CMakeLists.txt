# The campaign layer: a sweep of one `bruce` command as independent cases (plan, run, collect;
# docs/campaigns.md). Used by the CLI only (not installed): it runs cases as child processes of the
# bruce binary and writes the collected table as CSV and HDF5 (serial libhdf5 from Debian).
file(GLOB BRUCE_CAMPAIGN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(bruce_campaign STATIC ${BRUCE_CAMPAIGN_SOURCES})
add_library(bruce::campaign ALIAS bruce_campaign)
target_include_directories(bruce_campaign PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bruce_campaign PUBLIC bruce_common
  PRIVATE HDF5::HDF5 yaml-cpp nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)
bruce_warnings(bruce_campaign)
