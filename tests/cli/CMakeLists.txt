# Tests of the `isc` command line tool, of the mesh writers and atomic output,
# and of the installed CMake package. Run: ctest --test-dir build -L cli
find_package(nlohmann_json REQUIRED)  # imported targets are directory-scoped

# CLI tests: spawn build/bin/isc and check exit codes, messages and outputs.
add_executable(isc_cli_tests test_cli.cpp cli_test_util.cpp)
target_link_libraries(isc_cli_tests PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json isc_warnings)
target_include_directories(isc_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/libisc/include)
target_compile_definitions(isc_cli_tests PRIVATE
  ISC_CLI="$<TARGET_FILE:isc_cli>"
  ISC_CLI_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  ISC_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
add_dependencies(isc_cli_tests isc_cli)
gtest_discover_tests(isc_cli_tests TEST_PREFIX "cli." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS cli)

# Mesh writers and atomic output, through the library API.
add_executable(isc_mesh_io_tests test_mesh_io.cpp cli_test_util.cpp)
target_link_libraries(isc_mesh_io_tests PRIVATE isc GTest::gtest GTest::gtest_main isc_warnings)
target_include_directories(isc_mesh_io_tests PRIVATE ${CMAKE_SOURCE_DIR}/libisc/src)
target_compile_definitions(isc_mesh_io_tests PRIVATE ISC_CLI_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
gtest_discover_tests(isc_mesh_io_tests TEST_PREFIX "mesh_io." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS cli)

# The installed package: cmake --install this build into a temporary prefix,
# then configure, build and run tests/install (find_package(isc) + isc::isc).
add_test(NAME install.find_package
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_SOURCE_DIR}/tests/install
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-test
    -DCONFIG=$<CONFIG>
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DC_COMPILER=${CMAKE_C_COMPILER}
    -P ${CMAKE_SOURCE_DIR}/tests/install/run_install_test.cmake)
set_tests_properties(install.find_package PROPERTIES TIMEOUT 600 LABELS "cli;install")
