# Conformance vectors (README.md). `isc_conformance_gen OUTDIR` regenerates
# them; tests/test_conformance.cpp checks the committed files against the
# manifest and against a fresh run of the generator.
add_library(isc_conformance STATIC generate.cpp sha256.cpp)
target_include_directories(isc_conformance PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_SOURCE_DIR}/libisc/src)
target_link_libraries(isc_conformance PUBLIC isc PRIVATE ZLIB::ZLIB isc_warnings)
# The vectors are built with floating-point arithmetic that must not change.
target_compile_options(isc_conformance PRIVATE -ffp-contract=off)

add_executable(isc_conformance_gen generate_main.cpp)
target_link_libraries(isc_conformance_gen PRIVATE isc_conformance isc_warnings)

# test_conformance.cpp runs the generator: build it with the tests, whatever
# the order of add_subdirectory() calls at the top level.
function(isc_conformance_wire_tests)
  if(TARGET isc_tests)
    add_dependencies(isc_tests isc_conformance_gen)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL isc_conformance_wire_tests)
