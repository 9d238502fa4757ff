cmake_minimum_required(VERSION 3.25)
project(vvtlab VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VVT_WERROR "Treat warnings as errors" OFF)
option(VVT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VVT_BUILD_TESTS "Build unit and integration tests" ON)
option(VVT_BUILD_BENCH "Build benchmarks" ON)
option(VVT_CCACHE "Compile through ccache when it is installed" ON)
option(VVT_FAULT_INJECTION "Compile the test hooks that inject faults (test builds only)" OFF)
option(VVT_LIBFUZZER "clang: instrument everything for libFuzzer's coverage (tests/fuzz/run.sh)" OFF)

# ccache, keyed on paths relative to the source root so that a clone in another folder (CI) hits
# the same cache; the sloppiness is what precompiled headers need.
if(VVT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(VVT_CCACHE_PROGRAM ccache)
  if(VVT_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER
        ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
        CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
        ${VVT_CCACHE_PROGRAM})
  endif()
endif()
# Object files name their sources relative to the source root, wherever the clone is.
add_compile_options(-fdebug-prefix-map=${PROJECT_SOURCE_DIR}/=)

# Warnings for our own targets only (not for third-party headers, which come in as SYSTEM).
add_library(vvt_warnings INTERFACE)
target_compile_options(vvt_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                              -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual)
if(VVT_WERROR)
  target_compile_options(vvt_warnings INTERFACE -Werror)
endif()
if(VVT_SANITIZE)
  # The "Sanitize" build type: optimised enough for the long simulations, with debug info and
  # assertions on (no -DNDEBUG).
  set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g1")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC 12 reports false maybe-uninitialized warnings inside Boost.Beast's parser (boost::optional)
  # once ASan instrumentation changes inlining; -Werror would turn them into build failures.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()
if(VVT_LIBFUZZER)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VVT_LIBFUZZER needs clang (libFuzzer)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(cmake/VvtUnity.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(api)
add_subdirectory(server)
add_subdirectory(agent)

if(VVT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
