# A project of its own that uses an installed varp: defines a control law, registers it, and runs
# a hover stability analysis, a convergence study and a small Monte Carlo on it through the C++ API.
#
#   cmake --install build/release --prefix /tmp/varp          # in the varp tree
#   cmake -S examples/custom_law -B /tmp/custom -DCMAKE_PREFIX_PATH=/tmp/varp
#   cmake --build /tmp/custom && /tmp/custom/custom_law
cmake_minimum_required(VERSION 3.22)
project(varp_custom_law LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(varp CONFIG REQUIRED)

add_executable(custom_law main.cpp pd_law.cpp)
target_link_libraries(custom_law PRIVATE varp::studies)
