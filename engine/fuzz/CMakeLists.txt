# libFuzzer targets for the two readers of user input (issue 20), built with clang into build-fuzz/
# by scripts/fuzz.sh: the parameter reader (YAML text + --set overrides -> RunConfig + scheme keys)
# and the HDF5 IC reader, fed both a valid small IC's mutated bytes and files built from a
# structured description (shapes, types, attributes, values). Only the reader sources are
# compiled with the fuzzer's instrumentation, not the whole engine.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ARENA_FUZZ needs clang (libFuzzer): cmake -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14")
endif()
set(ARENA_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)

add_library(arena_fuzz_readers STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/../src/core/parameters.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../src/core/parameter_registry.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../src/core/swift_parameters.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../src/sim/run_config.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../src/io/hdf5_io.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../src/io/child_read.cpp)
target_include_directories(arena_fuzz_readers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../src ${HDF5_INCLUDE_DIRS})
target_compile_options(arena_fuzz_readers PUBLIC ${ARENA_FUZZ_FLAGS})
target_link_libraries(arena_fuzz_readers PUBLIC ${HDF5_C_LIBRARIES} yaml-cpp spdlog::spdlog)

foreach(target fuzz_parameters fuzz_ic_bytes fuzz_ic_structure)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE arena_fuzz_readers)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
