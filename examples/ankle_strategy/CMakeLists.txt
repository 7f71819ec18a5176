# A downstream project: its own balance controller on bruce's simulated BRUCE.
#   installed:  cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/bruce/is/installed
#   in-tree:    cmake -S . -B build -DBRUCE_SOURCE_DIR=/path/to/bruce-cfilcic   (add_subdirectory)
cmake_minimum_required(VERSION 3.22)
project(ankle_strategy LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

set(BRUCE_SOURCE_DIR "" CACHE PATH "Build bruce from this source folder instead of find_package(bruce)")
if(BRUCE_SOURCE_DIR)
  add_subdirectory(${BRUCE_SOURCE_DIR} bruce)
else()
  find_package(bruce 0.1 REQUIRED)
endif()
# Both ways set bruce_DATA_DIR: the bundled URDF and plant files.

add_executable(ankle_strategy main.cpp)
target_link_libraries(ankle_strategy PRIVATE bruce::model bruce::control)
target_compile_definitions(ankle_strategy PRIVATE BRUCE_DATA="${bruce_DATA_DIR}")
