# A C++ program that uses rotornav's core: add the project as a subdirectory and link
# rotornav_core. Build: cmake -S cpp/examples -B build-example && cmake --build build-example
# && ctest --test-dir build-example
cmake_minimum_required(VERSION 3.18...3.31)
project(rotornav_example LANGUAGES CXX)

add_subdirectory(../.. rotornav)  # the core only: no Python module, no tests

add_executable(match_scan match_scan.cpp)
target_link_libraries(match_scan PRIVATE rotornav_core)

enable_testing()
add_test(NAME match_scan COMMAND match_scan)
