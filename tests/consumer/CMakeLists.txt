# A project outside the tree that uses the installed package, as another project would:
#   cmake -S tests/consumer -B B -DCMAKE_PREFIX_PATH=<install prefix> && cmake --build B
# Built and run by the install_consumer test (install_test.cmake).
cmake_minimum_required(VERSION 3.20)
project(mader_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(mader_dds 0.1 CONFIG REQUIRED)

add_executable(mader-consumer main.cpp)
target_compile_options(mader-consumer PRIVATE -Wall -Wextra)
target_link_libraries(mader-consumer PRIVATE mader::planner mader::dds mader::sim)
