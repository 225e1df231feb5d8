cmake_minimum_required(VERSION 3.18)
project(troupe VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TROUPE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TROUPE_BUILD_BENCH "Build the Google Benchmark programs" ON)
set(TROUPE_ALLOCATOR "tcmalloc" CACHE STRING "Allocator linked into executables: tcmalloc or glibc")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Torch REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)

include(cmake/TroupeTargets.cmake)

add_subdirectory(src)
if(TROUPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TROUPE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
