# Controllers: Eigen only, never Simbody (runs on the robot's own computer). Every source in src/
# belongs to the library (so parallel work adds files without editing this list).
bruce_add_library(bruce_control)
target_link_libraries(bruce_control PUBLIC bruce_common Eigen3::Eigen)
# The QP baseline (qp_balance.cpp) solves with ALGLIB's minqp (Debian libalglib-dev, headers in
# /usr/include/libalglib, included as <libalglib/optimization.h>); kept private behind a pimpl.
find_package(ALGLIB REQUIRED)
target_link_libraries(bruce_control PRIVATE ${ALGLIB_LIB})
