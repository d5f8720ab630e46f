cmake_minimum_required(VERSION 3.25)
project(isc VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Compressed isosurfaces of regular-grid volumes")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ISC_WERROR "Treat compiler warnings as errors" OFF)
option(ISC_BUILD_TESTS "Build the GoogleTest suite and benchmarks" ON)
option(ISC_BUILD_CONVERTERS "Build the glTF/OBJ/VRML converters" ON)
option(ISC_BUILD_BENCHMARKS "Build the benchmarks of tests/bench (off in the sanitizer job)" ON)
option(ISC_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer (.ci/sanitize)" OFF)
option(ISC_FUZZ "Also build the libFuzzer targets of tests/fuzz (Clang only; implies ISC_SANITIZE)" OFF)
if(ISC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ISC_FUZZ needs Clang (e.g. CXX=clang++-14 CC=clang-14)")
  endif()
  set(ISC_SANITIZE ON)
  # Coverage instrumentation for every target; tests/fuzz links -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(ISC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

# Every executable of the build lands in build/bin/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(GNUInstallDirs)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)  # decode_surfaces(): one thread per core

# Warnings for our own targets only.
add_library(isc_warnings INTERFACE)
target_compile_options(isc_warnings INTERFACE -Wall -Wextra $<$<BOOL:${ISC_WERROR}>:-Werror>)

add_subdirectory(libisc)
if(ISC_BUILD_CONVERTERS AND EXISTS ${CMAKE_SOURCE_DIR}/converters/CMakeLists.txt)
  add_subdirectory(converters)
endif()
if(ISC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(conformance)
endif()
