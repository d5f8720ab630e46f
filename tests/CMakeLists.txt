find_package(nlohmann_json REQUIRED)
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB ISC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(isc_tests ${ISC_TEST_SOURCES})
target_link_libraries(isc_tests PRIVATE isc GTest::gtest GTest::gtest_main ZLIB::ZLIB nlohmann_json::nlohmann_json isc_warnings)
target_include_directories(isc_tests PRIVATE ${CMAKE_SOURCE_DIR}/libisc/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(isc_tests PRIVATE
  ISC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  ISC_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
  ISC_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
gtest_discover_tests(isc_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
if(TARGET isc_convert AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/converters/CMakeLists.txt)
  add_subdirectory(converters)
endif()
