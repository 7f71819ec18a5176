# State estimation: Eigen only, never Simbody (runs on the robot's own computer). Every source in
# src/ belongs to the library.
bruce_add_library(bruce_estimation)
target_link_libraries(bruce_estimation PUBLIC bruce_common Eigen3::Eigen)
