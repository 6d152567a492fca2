cmake_minimum_required(VERSION 3.25)
# The version has one home, kChoreoVersion in src/models/model_file.h (the model files and
# `choreo --version` print it); the CMake package and pkg-config file read it from there.
file(STRINGS src/models/model_file.h CHOREO_VERSION_LINE REGEX "kChoreoVersion = \"[0-9.]+\"")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" CHOREO_VERSION "${CHOREO_VERSION_LINE}")
project(choreo VERSION ${CHOREO_VERSION} LANGUAGES CXX)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS src/models/model_file.h)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(CHOREO_BUILD_TESTS "Build the test suite" ON)
option(CHOREO_BUILD_BENCH "Build choreo-bench" ON)

find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(fmt REQUIRED)
find_package(Torch REQUIRED)
find_package(SQLite3 REQUIRED)
find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# LibTorch's CMake config adds flags meant for its own build; keep only what consumers need.
set(CMAKE_CXX_FLAGS "${CMAKE_CXX_FLAGS} -Wall -Wextra -Wno-unused-parameter")

include(GNUInstallDirs)
add_subdirectory(src)
include(cmake/install.cmake)
if(CHOREO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CHOREO_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
