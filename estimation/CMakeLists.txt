# State estimation: Eigen only, never Simbody (runs on the robot's own computer). Every source in
# src/ belongs to the library.
file(GLOB BRUCE_ESTIMATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(bruce_estimation STATIC ${BRUCE_ESTIMATION_SOURCES})
add_library(bruce::estimation ALIAS bruce_estimation)
bruce_install_library(bruce_estimation)
target_include_directories(bruce_estimation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bruce_estimation PUBLIC bruce_common Eigen3::Eigen)
bruce_warnings(bruce_estimation)
