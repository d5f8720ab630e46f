# Converter tests. Run: ctest --test-dir build -L converters
#  - isc_convert_tests: GoogleTest, every tests/converters/test_*.cpp.
#  - converters.readers.*: the mesh exporters' output read by third-party
#    readers (Khronos glTF-Validator, three.js loaders) under Node.js, with the
#    npm packages of package.json installed by `npm ci` at the repository root.
find_package(GTest REQUIRED)
find_package(TinyGLTF REQUIRED)  # imported targets are directory-scoped
find_package(nlohmann_json REQUIRED)
include(GoogleTest)

file(GLOB ISC_CONVERT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(isc_convert_tests ${ISC_CONVERT_TEST_SOURCES})
target_link_libraries(isc_convert_tests PRIVATE isc_convert GTest::gtest GTest::gtest_main TinyGLTF::TinyGLTF
                                                nlohmann_json::nlohmann_json isc_warnings)
# White-box tests may use internal headers of the codec and of the converters.
target_include_directories(isc_convert_tests PRIVATE ${CMAKE_SOURCE_DIR}/libisc/src ${CMAKE_SOURCE_DIR}/converters/src
                                                     ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(isc_convert_tests PRIVATE
  ISC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  ISC_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
  ISC_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
# Some tests run the converter tools from ISC_BIN_DIR.
foreach(tool IN ITEMS isc2gltf isc2obj isc2vrml isc2stl isc_cli obj2isc gltf2isc vrml2isc stl2isc)
  if(TARGET ${tool})
    add_dependencies(isc_convert_tests ${tool})
  endif()
endforeach()
gtest_discover_tests(isc_convert_tests TEST_PREFIX "converters." DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600 LABELS converters)

# ---- Third-party reader checks of the exporters --------------------------------------
# Each case converts an .isc file with a tool and hands the output to
# tests/js/check_{gltf,obj,vrml,stl,vtk}.mjs with the decoded counts (export_case.mjs).
# Missing Node.js or node_modules makes them fail with a message saying what to
# install; they never skip silently. A missing source volume skips its cases.
if(NOT (TARGET isc_cli AND TARGET isc2gltf AND TARGET isc2obj AND TARGET isc2vrml))
  return()
endif()
find_program(ISC_NODE NAMES node nodejs DOC "Node.js for the third-party reader checks")
set(ISC_JS_DIR ${CMAKE_SOURCE_DIR}/tests/js)
set(ISC_READERS_WORK ${CMAKE_CURRENT_BINARY_DIR}/readers)
file(MAKE_DIRECTORY ${ISC_READERS_WORK})

if(NOT ISC_NODE)
  add_test(NAME converters.readers.node
           COMMAND ${CMAKE_COMMAND} -E echo
                   "Node.js not found: install it (Debian: nodejs npm), run 'npm ci' in ${CMAKE_SOURCE_DIR}, reconfigure")
  set_tests_properties(converters.readers.node PROPERTIES FAIL_REGULAR_EXPRESSION "not found" LABELS "converters;readers")
  return()
endif()

# isc_reader_checks(NAME VOLUME ISO TBITS CASES...): encodes VOLUME at ISO with
# TBITS into NAME.isc (a fixture), then one test per case "LABEL|TOOL|EXT|OPTIONS"
# (OPTIONS separated by spaces).
function(isc_reader_checks name volume iso tbits)
  if(NOT EXISTS ${volume})
    add_test(NAME converters.readers.${name}
             COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: ${volume} is absent (reconfigure once it is installed)")
    set_tests_properties(converters.readers.${name} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:"
                         LABELS "converters;readers")
    return()
  endif()
  set(isc_file ${ISC_READERS_WORK}/${name}.isc)
  add_test(NAME converters.readers.${name}.encode
           COMMAND $<TARGET_FILE:isc_cli> encode ${volume} -o ${isc_file} --iso ${iso} --tbits ${tbits} --force --quiet)
  set_tests_properties(converters.readers.${name}.encode PROPERTIES
                       FIXTURES_SETUP isc_readers_${name} LABELS "converters;readers" TIMEOUT 300)
  foreach(case IN LISTS ARGN)
    string(REPLACE "|" ";" fields "${case}")
    list(GET fields 0 label)
    list(GET fields 1 tool)
    list(GET fields 2 ext)
    list(LENGTH fields n)
    set(options "")
    if(n GREATER 3)
      list(GET fields 3 options_text)
      separate_arguments(options UNIX_COMMAND "${options_text}")
    endif()
    add_test(NAME converters.readers.${name}.${label}
             COMMAND ${ISC_NODE} ${ISC_JS_DIR}/export_case.mjs --isc-cli $<TARGET_FILE:isc_cli>
                     --tool $<TARGET_FILE:${tool}> ${isc_file} ${ISC_READERS_WORK}/${name}_${label}.${ext} ${options})
    set_tests_properties(converters.readers.${name}.${label} PROPERTIES
                         FIXTURES_REQUIRED isc_readers_${name} LABELS "converters;readers" TIMEOUT 600)
  endforeach()
endfunction()

# Small volume: every variant.
isc_reader_checks(fuel ${CMAKE_SOURCE_DIR}/../shared/data/fuel.nii.gz 50 8
  "glb|isc2gltf|glb"
  "glb_normals|isc2gltf|glb|--normals"
  "glb_scaled|isc2gltf|glb|--scale 0.001"
  "gltf_bin|isc2gltf|gltf"
  "gltf_bin_normals_scaled|isc2gltf|gltf|--normals --scale 0.001"
  "gltf_embed|isc2gltf|gltf|--embed"
  "gltf_embed_normals|isc2gltf|gltf|--embed --normals"
  "obj|isc2obj|obj"
  "obj_normals_scaled|isc2obj|obj|--normals --scale 0.001"
  "wrl|isc2vrml|wrl"
  "wrl_normals_scaled|isc2vrml|wrl|--normals --scale 0.001"
  "stl|isc2stl|stl"
  "stl_scaled|isc2stl|stl|--scale 0.001"
  "vtk|isc2vtk|vtk"
  "vtk_normals_scaled|isc2vtk|vtk|--normals --scale 0.001")
# Three nested surfaces: materials (see-through around the innermost), --z-up.
isc_reader_checks(fuel_nested ${CMAKE_SOURCE_DIR}/../shared/data/fuel.nii.gz "10,50,150" 8
  "glb|isc2gltf|glb"
  "glb_z_up_opacity|isc2gltf|glb|--z-up --opacity 0.25"
  "gltf_opaque|isc2gltf|gltf|--opacity 1"
  "wrl|isc2vrml|wrl"
  "wrl_opacity|isc2vrml|wrl|--opacity 0.7"
  "vtk|isc2vtk|vtk")
# Colin27 skin (Debian mricron-data), ~0.55 M vertices, 1.1 M triangles: the
# large case. three.js's OBJ and VRML parsers take tens of
# seconds on it, so those run once each.
isc_reader_checks(ch2 /usr/share/mricron/templates/ch2.nii.gz 30 4
  "glb|isc2gltf|glb"
  "glb_normals_scaled|isc2gltf|glb|--normals --scale 0.001"
  "gltf_bin|isc2gltf|gltf"
  "gltf_embed_normals|isc2gltf|gltf|--embed --normals"
  "obj_normals|isc2obj|obj|--normals"
  "wrl|isc2vrml|wrl")
# Skin and white matter in one file (runs where ../shared is absent, as in CI).
isc_reader_checks(ch2_nested /usr/share/mricron/templates/ch2.nii.gz "30,100" 4
  "glb_z_up|isc2gltf|glb|--z-up")

# STL written by a third-party tool (three.js's STLExporter, binary and ASCII,
# from isc2stl's file as its STLLoader reads it) must transcode exactly.
if(TARGET isc2stl AND TARGET stl2isc AND EXISTS ${CMAKE_SOURCE_DIR}/../shared/data/fuel.nii.gz)
  add_test(NAME converters.readers.stl_third_party
           COMMAND ${ISC_NODE} ${ISC_JS_DIR}/stl_third_party.mjs --isc-cli $<TARGET_FILE:isc_cli>
                   --isc2stl $<TARGET_FILE:isc2stl> --stl2isc $<TARGET_FILE:stl2isc>
                   ${ISC_READERS_WORK}/fuel.isc ${ISC_READERS_WORK}/stl_third_party)
  set_tests_properties(converters.readers.stl_third_party PROPERTIES
                       FIXTURES_REQUIRED isc_readers_fuel LABELS "converters;readers" TIMEOUT 300)
endif()

# Meshes written by meshio must transcode exactly: VTK legacy UNSTRUCTURED_GRID
# (versions 4.2 and 5.1, BINARY and ASCII) through vtk2isc, PLY (binary and
# ASCII) through ply2isc. Debian's Python has meshio (python3-meshio); another
# one first on PATH may not.
if(EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter)
if(TARGET vtk2isc AND TARGET ply2isc AND TARGET obj2isc AND Python3_EXECUTABLE AND
   EXISTS ${CMAKE_SOURCE_DIR}/../shared/data/fuel.nii.gz)
  add_test(NAME converters.readers.meshio_third_party
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/meshio_third_party.py ${CMAKE_BINARY_DIR}/bin
                   ${ISC_READERS_WORK}/fuel.isc ${ISC_READERS_WORK}/meshio_third_party)
  set_tests_properties(converters.readers.meshio_third_party PROPERTIES
                       FIXTURES_REQUIRED isc_readers_fuel LABELS "converters;readers" TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "[1-9][0-9]* meshio files transcoded exactly, 0 failed"
                       SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()

# The checks themselves must be able to fail (broken files, wrong counts).
if(EXISTS ${CMAKE_SOURCE_DIR}/../shared/data/fuel.nii.gz)
  add_test(NAME converters.readers.selftest
           COMMAND ${ISC_NODE} ${ISC_JS_DIR}/selftest.mjs --bin ${CMAKE_BINARY_DIR}/bin
                   ${ISC_READERS_WORK}/fuel.isc ${ISC_READERS_WORK}/selftest)
  set_tests_properties(converters.readers.selftest PROPERTIES
                       FIXTURES_REQUIRED isc_readers_fuel LABELS "converters;readers" TIMEOUT 300)
endif()
