# A program that uses choreo as an installed library, the way another project would:
#   cmake -S examples/dance -B build-example -DCMAKE_PREFIX_PATH=/where/choreo/is/installed
cmake_minimum_required(VERSION 3.25)
project(choreo_dance_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(choreo 0.2 REQUIRED)
add_executable(dance main.cpp)
target_link_libraries(dance PRIVATE choreo::choreo)
