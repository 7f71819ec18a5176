# The stiff integrators (bruce::ode): SUNDIALS CVODE behind cvode_solver.hpp, and the project's
# own Rosenbrock-W method ROS34PW2 (rosenbrock.hpp, Eigen only), both on the OdeSystem interface
# (ode_system.hpp). The only place SUNDIALS CVODE is used. A shared library with the SUNDIALS 6
# static archives inside, every symbol hidden but the project's own: Debian's libSimTKmath
# exports ~100 symbols of an old bundled SUNDIALS (N_VClone, DenseGETRF, ...) that would
# otherwise bind across the two (docs/theory.md section 7). The SUNDIALS archives come before
# Simbody on any link line because they are linked here, inside, and nothing outside sees them.
add_library(bruce_ode SHARED src/cvode_solver.cpp src/rosenbrock.cpp)
add_library(bruce::ode ALIAS bruce_ode)
bruce_install_library(bruce_ode)
target_include_directories(bruce_ode PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(bruce_ode PRIVATE BRUCE_ODE_BUILDING)
set_target_properties(bruce_ode PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
target_link_libraries(bruce_ode PRIVATE
  SUNDIALS::cvode_static SUNDIALS::nvecserial_static SUNDIALS::sunlinsoldense_static
  SUNDIALS::sunmatrixdense_static Eigen3::Eigen)
target_link_options(bruce_ode PRIVATE LINKER:--exclude-libs,ALL LINKER:-Bsymbolic)
bruce_warnings(bruce_ode)
