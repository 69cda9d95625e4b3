cmake_minimum_required(VERSION 3.18...3.31)
project(rotornav LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_core NB_STATIC
  cpp/bindings.cpp
  cpp/raycast.cpp
  cpp/grid.cpp
  cpp/neighbourhood.cpp
  cpp/surface.cpp
  cpp/match.cpp
  cpp/astar.cpp
  cpp/field.cpp
  cpp/heli.cpp
)
# No errno from sqrt and no trapping floating point: the same IEEE results, but loops with
# sqrt and selects (the matcher's objective) may vectorise.
target_compile_options(_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-O3 -fno-math-errno -fno-trapping-math -Wall -Wextra>)
install(TARGETS _core LIBRARY DESTINATION rotornav)
