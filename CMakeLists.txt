cmake_minimum_required(VERSION 3.20)
project(sph_arena VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ARENA_NATIVE "Optimise for the host CPU (-march=native)" ON)
option(ARENA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ARENA_TESTS "Build the GoogleTest suite" ON)
option(ARENA_FUZZ "Build only the libFuzzer targets of engine/fuzz (clang; scripts/fuzz.sh uses build-fuzz/)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_compile_options(-Wall -Wextra -Wpedantic)
if(ARENA_NATIVE)
  add_compile_options(-march=native)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3 -fno-math-errno)
endif()
if(ARENA_SANITIZE)
  # Any finding fails the process (and so the test), not just a message.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The git commit goes into --version, snapshots and run summaries.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE ARENA_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ARENA_GIT_COMMIT)
  set(ARENA_GIT_COMMIT "unknown")
endif()

if(ARENA_TESTS)
  enable_testing()
endif()
add_subdirectory(engine)
