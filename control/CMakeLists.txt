# Controllers: Eigen only, never Simbody (runs on the robot's own computer).
add_library(bruce_control STATIC src/joint_pd.cpp)
add_library(bruce::control ALIAS bruce_control)
target_include_directories(bruce_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bruce_control PUBLIC bruce_common Eigen3::Eigen)
bruce_warnings(bruce_control)
