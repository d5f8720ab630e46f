# The core codec: depends on zlib and nothing heavier.
file(GLOB_RECURSE ISC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(isc ${ISC_SOURCES})
add_library(isc::isc ALIAS isc)
target_include_directories(isc
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(isc PRIVATE ZLIB::ZLIB Threads::Threads $<BUILD_INTERFACE:isc_warnings>)
# §11.4: decoded float positions are defined bit for bit; forbid fused multiply-add.
target_compile_options(isc PRIVATE -ffp-contract=off)
set_target_properties(isc PROPERTIES POSITION_INDEPENDENT_CODE ON VERSION ${PROJECT_VERSION} SOVERSION 0)

# The `isc` command line tool.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB ISC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
add_executable(isc_cli ${ISC_CLI_SOURCES})
set_target_properties(isc_cli PROPERTIES OUTPUT_NAME isc)
target_include_directories(isc_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tools ${CMAKE_CURRENT_SOURCE_DIR}/src)  # src: util/parallel.h
target_link_libraries(isc_cli PRIVATE isc CLI11::CLI11 nlohmann_json::nlohmann_json isc_warnings)

# Installation and the exported CMake package: find_package(isc) + isc::isc.
include(CMakePackageConfigHelpers)
install(TARGETS isc EXPORT iscTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS isc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/isc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT iscTargets NAMESPACE isc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isc)
configure_package_config_file(cmake/iscConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/iscConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/iscConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/iscConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/iscConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isc)
