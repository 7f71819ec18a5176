# peer/: BRUCE in MuJoCo (header-only), the independent engine of tests/test_mujoco_peer.cpp and
# bench/bench_vs_mujoco.cpp. Built only when Debian's libmujoco-dev is present (BRUCE_HAVE_MUJOCO).
# MuJoCo is found by hand: Debian's mujocoConfig.cmake names /usr/include/libqhull_r, which the
# package does not depend on, and CMake refuses the imported target when that folder is absent.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  set(BRUCE_HAVE_MUJOCO TRUE PARENT_SCOPE)
  add_library(bruce_mujoco_peer INTERFACE)
  target_include_directories(bruce_mujoco_peer INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_include_directories(bruce_mujoco_peer SYSTEM INTERFACE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(bruce_mujoco_peer INTERFACE ${MUJOCO_LIBRARY} urdfdom::urdfdom_model bruce_model)
else()
  set(BRUCE_HAVE_MUJOCO FALSE PARENT_SCOPE)
  message(STATUS "libmujoco-dev not found: the MuJoCo peer test and benchmark are not built")
endif()
