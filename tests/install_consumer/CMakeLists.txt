# A project of its own that uses an installed awquad as a C++ package (run by
# tests/install_consumer/run.cmake against a `cmake --install` into a temporary prefix).
cmake_minimum_required(VERSION 3.22)
project(awquad_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(awquad 0.1 REQUIRED CONFIG)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE awquad::sim awquad::io)
