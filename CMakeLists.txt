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

# Every executable of the build lands in build/bin/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(GNUInstallDirs)
find_package(ZLIB REQUIRED)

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
