# The project's own stiff integrator (ROS34PW2) and the OdeSystem interface it shares with the
# CVODE component (model/cvode). No SUNDIALS here: a plain static library on Eigen.
add_library(bruce_ode_headers INTERFACE)
target_include_directories(bruce_ode_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_library(bruce_ode STATIC src/rosenbrock.cpp)
add_library(bruce::ode ALIAS bruce_ode)
target_link_libraries(bruce_ode PUBLIC bruce_ode_headers Eigen3::Eigen)
bruce_warnings(bruce_ode)
