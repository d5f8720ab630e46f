# Fuzz targets (libFuzzer) and their corpus replay (tests/fuzz/README.md in the
# project README, section "Fuzzing and sanitizers").
#
# Every target fuzz_<name>.cpp defines LLVMFuzzerTestOneInput. The normal
# build links each one with replay_main.cpp into bin/replay_<name>, and ctest
# runs it over tests/fuzz/corpus/<name>/ (test fuzz.replay.<name>). With
# -DISC_FUZZ=ON (Clang) each is also linked with -fsanitize=fuzzer into
# bin/fuzz_<name>, a libFuzzer binary.
# codec2 builds its .isc input from grid dims, counts and three raw streams
# (§6.4); transcode a small volume (its decoded mesh re-coded exactly) or an
# OBJ mesh (fuzz_transcode.cpp); nifti_pair and detached write a header and its data file (.hdr/.img,
# NRRD "data file:", MetaImage ElementDataFile).
set(ISC_FUZZ_TARGETS isc nifti nrrd metaimage vti mrc cube vtk dx raw roundtrip codec2 nifti_pair detached)
if(TARGET isc_convert)
  list(APPEND ISC_FUZZ_TARGETS gltf obj vrml stl vtk_mesh ply dicom transcode)
endif()

add_library(isc_fuzz_util STATIC fuzz_util.cpp)
target_link_libraries(isc_fuzz_util PUBLIC isc PRIVATE isc_warnings)

foreach(name ${ISC_FUZZ_TARGETS})
  set(libs isc isc_fuzz_util ZLIB::ZLIB isc_warnings)
  if(name STREQUAL "gltf" OR name STREQUAL "obj" OR name STREQUAL "vrml" OR name STREQUAL "stl" OR name STREQUAL "vtk_mesh" OR name STREQUAL "ply" OR
     name STREQUAL "dicom" OR
     name STREQUAL "transcode")
    list(APPEND libs isc_convert)
  endif()
  add_executable(replay_${name} fuzz_${name}.cpp replay_main.cpp)
  target_link_libraries(replay_${name} PRIVATE ${libs})
  target_include_directories(replay_${name} PRIVATE ${CMAKE_SOURCE_DIR}/converters/src ${CMAKE_SOURCE_DIR}/libisc/src)
  add_test(NAME fuzz.replay.${name} COMMAND replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz.replay.${name} PROPERTIES TIMEOUT 600 LABELS fuzz)
  if(ISC_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${libs})
    target_include_directories(fuzz_${name} PRIVATE ${CMAKE_SOURCE_DIR}/converters/src ${CMAKE_SOURCE_DIR}/libisc/src)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

# Resource limits: hostile small inputs under a counting operator new
# (test_limits.cpp states the bounds). Not in the libFuzzer build, whose
# runtime has its own allocator hooks.
if(NOT ISC_FUZZ)
  find_package(GTest REQUIRED)
  add_executable(isc_limits_tests test_limits.cpp)
  target_link_libraries(isc_limits_tests PRIVATE isc GTest::gtest GTest::gtest_main ZLIB::ZLIB isc_warnings)
  target_include_directories(isc_limits_tests PRIVATE ${CMAKE_SOURCE_DIR}/libisc/src)
  target_compile_definitions(isc_limits_tests PRIVATE ISC_LIMITS_TMP="${CMAKE_CURRENT_BINARY_DIR}/limits-tmp")
  if(TARGET isc_convert)
    target_link_libraries(isc_limits_tests PRIVATE isc_convert)
    target_compile_definitions(isc_limits_tests PRIVATE ISC_HAVE_CONVERT=1)
  endif()
  gtest_discover_tests(isc_limits_tests TEST_PREFIX "limits." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS fuzz)
endif()
