# A downstream C++ project: finds the installed fmcwtrack and links fmcwtrack::core.
cmake_minimum_required(VERSION 3.16)
project(fmcwtrack_consumer LANGUAGES CXX)
find_package(fmcwtrack 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE fmcwtrack::core)
enable_testing()
add_test(NAME consumer_runs COMMAND consumer)
