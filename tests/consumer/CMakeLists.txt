# A tiny project that uses an installed vsaopt the way another lab's code would.
cmake_minimum_required(VERSION 3.25)
project(vsaopt_consumer LANGUAGES CXX)
find_package(vsaopt REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vsaopt::vsaopt)
