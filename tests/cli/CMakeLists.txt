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
  ISC_VTK_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/vtk_fixtures"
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

# `isc validate` (tests/cli/test_validate.cpp): every conformance vector, the
# JSON report, and with the converters (--topology) the real volumes.
add_executable(isc_validate_tests test_validate.cpp cli_test_util.cpp)
target_link_libraries(isc_validate_tests PRIVATE isc GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json isc_warnings)
target_compile_definitions(isc_validate_tests PRIVATE
  ISC_CLI="$<TARGET_FILE:isc_cli>"
  ISC_CLI_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  ISC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  ISC_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
  $<$<TARGET_EXISTS:isc_convert>:ISC_CLI_HAS_TOPOLOGY=1>)
add_dependencies(isc_validate_tests isc_cli)
gtest_discover_tests(isc_validate_tests TEST_PREFIX "cli.validate." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS cli)

# conformance/run: any decoder over conformance/manifest.json (Python 3, standard
# library only): ours (OBJ and PLY) and the reference decoder; and the runner
# itself must fail on decoders that accept invalid files, write wrong meshes or
# leave output behind.
# Debian's /usr/bin/python3 when present: a version-manager shim first on PATH
# can add half a second per decoder run (the runner starts one per vector).
if(EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(ISC_CONF_RUN ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/conformance/run)
  add_test(NAME conformance.run.isc_obj
           COMMAND ${ISC_CONF_RUN} --decoder "$<TARGET_FILE:isc_cli> decode {in} -o {out} --force --quiet" --jobs 2 --quiet)
  add_test(NAME conformance.run.isc_ply
           COMMAND ${ISC_CONF_RUN} --decoder "$<TARGET_FILE:isc_cli> decode {in} -o {out} --force --quiet"
                   --format ply --jobs 2 --quiet)
  add_test(NAME conformance.run.reference
           COMMAND ${ISC_CONF_RUN} --decoder "${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/conformance/reference/isc_ref.py decode {in} {out}"
                   --jobs 2 --quiet)
  set_tests_properties(conformance.run.isc_obj conformance.run.isc_ply conformance.run.reference PROPERTIES
                       LABELS "cli;conformance" TIMEOUT 600 PROCESSORS 2
                       PASS_REGULAR_EXPRESSION "[0-9]+ of [0-9]+ vectors passed \\([0-9]+ valid, [0-9]+ invalid\\), 0 failed")
  # Volume readers against third-party tools (tests/cli/check_<format>.py ISC
  # WORK_DIR; "SKIPPED: ..." without the tools' Python packages):
  #   mrc   mrcfile (maps it writes) and gemmi (unit cells, and its placement
  #         of two real maps of python3-griddataformats);
  #   cube  ASE (cube files it writes, read back by it);
  #   vtk   teem (real volumes it writes as legacy VTK, read back by it) and
  #         VTK (the files of tests/cli/vtk_fixtures, with VTK's readings);
  #   dx    GridDataFormats (OpenDX files it writes, a real X-ray map among
  #         them, and the two it ships, read back by it).
  foreach(check IN ITEMS "mrc|MRC/CCP4 maps checked against mrcfile and gemmi"
                         "cube|cube files checked against ASE"
                         "vtk|VTK legacy files checked against teem and VTK"
                         "dx|OpenDX files checked against GridDataFormats")
    string(REPLACE "|" ";" fields "${check}")
    list(GET fields 0 format)
    list(GET fields 1 summary)
    add_test(NAME volume.${format}.third_party
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_${format}.py $<TARGET_FILE:isc_cli>
                     ${CMAKE_CURRENT_BINARY_DIR}/${format})
    set_tests_properties(volume.${format}.third_party PROPERTIES LABELS "cli;volume" TIMEOUT 300
                         PASS_REGULAR_EXPRESSION "[1-9][0-9]* ${summary}, 0 failed"
                         SKIP_REGULAR_EXPRESSION "SKIPPED:")
  endforeach()
  # The normative pseudocode of spec §6.4 itself, run over the codec-2 vectors
  # and compared with the reference decoder.
  add_test(NAME spec.pseudocode.codec2
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/conformance/reference/spec_pseudocode.py ${CMAKE_SOURCE_DIR})
  set_tests_properties(spec.pseudocode.codec2 PROPERTIES LABELS "conformance" TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "[1-9][0-9]* codec-2 surfaces and vectors checked against the spec's pseudocode, 0 failed")
  # Self-tests: each broken decoder must make the runner report the failure
  # (PASS_REGULAR_EXPRESSION: the runner's FAIL line and its summary).
  add_test(NAME conformance.run.selftest_accepts_invalid
           COMMAND ${ISC_CONF_RUN} --decoder "cp {in} {out}" --only invalid/bad_magic.isc)
  add_test(NAME conformance.run.selftest_wrong_mesh
           COMMAND ${ISC_CONF_RUN} --decoder
                   "sh -c '$<TARGET_FILE:isc_cli> decode \"$1\" -o \"$2\" --quiet && sed -i \"0,/^f /s/^f \\([0-9]*\\) \\([0-9]*\\) /f \\2 \\1 /\" \"$2\"' _ {in} {out}"
                   --only valid/voxel_u8)
  add_test(NAME conformance.run.selftest_leaves_output
           COMMAND ${ISC_CONF_RUN} --decoder "sh -c 'echo partial > \"$2\"; exit 2' _ {in} {out}" --only invalid/bad_magic.isc)
  add_test(NAME conformance.run.selftest_fails_valid
           COMMAND ${ISC_CONF_RUN} --decoder "false {in} {out}" --only valid/voxel_u8)
  set_tests_properties(conformance.run.selftest_accepts_invalid PROPERTIES
                       PASS_REGULAR_EXPRESSION "FAIL  invalid/bad_magic.isc .*exit status 0 on an invalid file.*0 of 1 vectors passed")
  set_tests_properties(conformance.run.selftest_wrong_mesh PROPERTIES
                       PASS_REGULAR_EXPRESSION "FAIL  valid/voxel_u8.isc .*surface 0: sha256 .*0 of 1 vectors passed")
  set_tests_properties(conformance.run.selftest_leaves_output PROPERTIES
                       PASS_REGULAR_EXPRESSION "FAIL  invalid/bad_magic.isc .*left out.obj behind.*0 of 1 vectors passed")
  set_tests_properties(conformance.run.selftest_fails_valid PROPERTIES
                       PASS_REGULAR_EXPRESSION "FAIL  valid/voxel_u8.isc .*exit status 1 on a valid file.*0 of 1 vectors passed")
  set_tests_properties(conformance.run.selftest_accepts_invalid conformance.run.selftest_wrong_mesh
                       conformance.run.selftest_leaves_output conformance.run.selftest_fails_valid
                       PROPERTIES LABELS "cli;conformance" TIMEOUT 120)
endif()
