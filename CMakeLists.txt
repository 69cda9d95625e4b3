cmake_minimum_required(VERSION 3.18...3.31)
project(rotornav LANGUAGES CXX)

# rotornav's compiled core: the loops that run per beam, per cell or per integration step,
# C++17 and the standard library only. It builds as a library, rotornav_core, that a C++
# program can link (add_subdirectory this folder; see cpp/examples), and, under pip
# (scikit-build-core), as the Python module rotornav._core that links it.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

if(DEFINED SKBUILD)  # set by scikit-build-core: pip is building the Python package
  set(ROTORNAV_PYTHON_DEFAULT ON)
else()
  set(ROTORNAV_PYTHON_DEFAULT OFF)
endif()
option(ROTORNAV_PYTHON "Build the Python module rotornav._core (on under pip)" ${ROTORNAV_PYTHON_DEFAULT})
option(ROTORNAV_TESTS "Build the C++ tests (CTest)" OFF)

add_library(rotornav_core STATIC
  cpp/raycast.cpp
  cpp/grid.cpp
  cpp/neighbourhood.cpp
  cpp/surface.cpp
  cpp/match.cpp
  cpp/astar.cpp
  cpp/field.cpp
  cpp/heli.cpp
)
add_library(rotornav::core ALIAS rotornav_core)
target_include_directories(rotornav_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include)
set_target_properties(rotornav_core PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into a shared module
# No errno from sqrt and no trapping floating point: the same IEEE results, but loops with
# sqrt and selects (the matcher's objective) may vectorise.
target_compile_options(rotornav_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-O3 -fno-math-errno -fno-trapping-math -Wall -Wextra>)

if(ROTORNAV_PYTHON)
  find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(nanobind CONFIG REQUIRED)
  nanobind_add_module(_core NB_STATIC
    cpp/bindings/module.cpp
    cpp/bindings/raycast.cpp
    cpp/bindings/grid.cpp
    cpp/bindings/match.cpp
    cpp/bindings/field.cpp
    cpp/bindings/astar.cpp
    cpp/bindings/heli.cpp
  )
  target_link_libraries(_core PRIVATE rotornav_core)
  target_compile_options(_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-O3 -fno-math-errno -fno-trapping-math -Wall -Wextra>)
  install(TARGETS _core LIBRARY DESTINATION rotornav)
endif()

if(ROTORNAV_TESTS)
  enable_testing()
  add_executable(rotornav_core_tests cpp/tests/test_core.cpp)
  target_link_libraries(rotornav_core_tests PRIVATE rotornav_core)
  add_test(NAME rotornav_core_tests COMMAND rotornav_core_tests)
endif()
