if(ARENA_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

file(GLOB_RECURSE ARENA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER ARENA_SOURCES EXCLUDE REGEX ".*/src/main\\.cpp$")

# The commit goes into --version, snapshots, run summaries and restart files through one generated
# file, rewritten at every build only when the commit (or the dirty flag) changed.
set(ARENA_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_custom_target(arena_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DARENA_VERSION=${PROJECT_VERSION}
    -DIN=${CMAKE_CURRENT_SOURCE_DIR}/src/core/version.cpp.in -DOUT=${ARENA_VERSION_CPP}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${ARENA_VERSION_CPP} VERBATIM)

add_library(arena_core STATIC ${ARENA_SOURCES} ${ARENA_VERSION_CPP})
add_dependencies(arena_core arena_version)
target_include_directories(arena_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
target_link_libraries(arena_core PUBLIC ${HDF5_C_LIBRARIES} yaml-cpp spdlog::spdlog OpenMP::OpenMP_CXX
  nlohmann_json::nlohmann_json)

add_executable(arena src/main.cpp)
target_link_libraries(arena PRIVATE arena_core CLI11::CLI11)

if(ARENA_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB ARENA_TESTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.cpp)
  # Labels for scripts/test.sh: every test runs in the Release build; the sanitized build
  # (AddressSanitizer + UBSan) runs those labelled "sanitize": the unit tests of the parts that
  # handle memory and input (readers, writers, lists, trees, gravity, restart pieces, the command
  # line), the derivative checks (the density and force loops of every scheme and kernel) and a
  # short whole run of every scheme at one and two threads (test_thread_count). The physics
  # suites (many runs of seconds to minutes, labelled "physics") run once, in Release: under the
  # sanitizers they took most of the test command's time, running loops the short runs also run.
  set(ARENA_PHYSICS_TESTS test_anarchy_pu test_gizmo test_restart test_simulation)
  foreach(test_source ${ARENA_TESTS_SOURCES})
    get_filename_component(test_name ${test_source} NAME_WE)
    add_executable(${test_name} ${test_source})
    target_link_libraries(${test_name} PRIVATE arena_core GTest::gtest_main)
    target_compile_definitions(${test_name} PRIVATE ARENA_BINARY="$<TARGET_FILE:arena>"
      ARENA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    add_dependencies(${test_name} arena)
    set(test_label sanitize)
    if(test_name IN_LIST ARENA_PHYSICS_TESTS)
      set(test_label physics)
    endif()
    # PRE_TEST: ctest lists the cases when it runs, with the labels of this file as it is now (a
    # label change must not wait for each test binary to be relinked).
    gtest_discover_tests(${test_name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${test_label})
  endforeach()
endif()
