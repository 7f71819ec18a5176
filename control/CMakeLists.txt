# Controllers: Eigen only, never Simbody (runs on the robot's own computer). Every source in src/
# belongs to the library (so parallel work adds files without editing this list).
file(GLOB BRUCE_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(bruce_control STATIC ${BRUCE_CONTROL_SOURCES})
add_library(bruce::control ALIAS bruce_control)
bruce_install_library(bruce_control)
target_include_directories(bruce_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bruce_control PUBLIC bruce_common Eigen3::Eigen)
bruce_warnings(bruce_control)
# The QP baseline (qp_balance.cpp) solves with ALGLIB's minqp (Debian libalglib-dev, headers in
# /usr/include/libalglib, included as <libalglib/optimization.h>); kept private behind a pimpl.
find_package(ALGLIB REQUIRED)
target_link_libraries(bruce_control PRIVATE ${ALGLIB_LIB})
