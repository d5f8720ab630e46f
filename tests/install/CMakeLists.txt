# A consumer of the installed libisc package: find_package(isc) + isc::isc.
# Built by the CTest test install.find_package (tests/cli/CMakeLists.txt)
# against a fresh `cmake --install` of the build tree; also usable by hand:
#   cmake -S tests/install -B /tmp/consumer -DCMAKE_PREFIX_PATH=/your/prefix
cmake_minimum_required(VERSION 3.25)
project(isc_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(isc 0.1 REQUIRED)
message(STATUS "isc ${isc_VERSION} from ${isc_DIR}")
if(DEFINED EXPECTED_PREFIX)
  file(REAL_PATH "${EXPECTED_PREFIX}" expected_prefix)
  file(REAL_PATH "${isc_DIR}" found_dir)
  string(FIND "${found_dir}" "${expected_prefix}/" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "isc was found in ${isc_DIR}, not under ${EXPECTED_PREFIX}")
  endif()
endif()

add_executable(app main.cpp)
target_compile_options(app PRIVATE -Wall -Wextra -Werror)
target_link_libraries(app PRIVATE isc::isc)
