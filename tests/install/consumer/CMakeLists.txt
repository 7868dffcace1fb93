# A project outside flctune that uses an installed flctune (tests/install/consumer_test.cmake).
cmake_minimum_required(VERSION 3.25)
project(flctune_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(flctune 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE flctune::apps)
