# Converters: .isc <-> glTF 2.0 / OBJ / VRML97, and meshes -> .isc (transcode or
# resample). tinygltf and CGAL live here, never in the core codec.
find_package(TinyGLTF REQUIRED)
find_package(CGAL REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
# DICOM JPEG 2000 and JPEG-LS frames (src/import/image_codecs.cpp).
find_package(OpenJPEG REQUIRED)
find_package(charls REQUIRED)

file(GLOB_RECURSE ISC_CONVERT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(isc_convert ${ISC_CONVERT_SOURCES})
add_library(isc::convert ALIAS isc_convert)
target_include_directories(isc_convert
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/libisc/src)
# Debian ships tinygltf as a shared library (libtinygltf2d) with its CMake package.
target_link_libraries(isc_convert PUBLIC isc PRIVATE TinyGLTF::TinyGLTF CGAL::CGAL nlohmann_json::nlohmann_json
                      ${OPENJPEG_LIBRARIES} charls $<BUILD_INTERFACE:isc_warnings>)
target_include_directories(isc_convert SYSTEM PRIVATE ${OPENJPEG_INCLUDE_DIRS})
target_compile_options(isc_convert PRIVATE -ffp-contract=off)

# The command-line drivers, compiled once for the six named commands and
# `isc convert` (tools/tool_drivers.h: CLI11 is header-only, so every file
# that parses a command line compiles its parser again).
add_library(isc_convert_tools STATIC tools/export_tool.cpp tools/import_tool.cpp tools/tool_specs.cpp)
target_include_directories(isc_convert_tools
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools
  PRIVATE ${CMAKE_SOURCE_DIR}/libisc/src ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(isc_convert_tools PUBLIC isc_convert PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json isc_warnings)

# Named commands: thin entry points onto the drivers (converters/tools/<name>.cpp).
foreach(name isc2gltf isc2obj isc2vrml isc2stl isc2vtk obj2isc gltf2isc vrml2isc stl2isc vtk2isc ply2isc)
  add_executable(${name} tools/${name}.cpp)
  target_link_libraries(${name} PRIVATE isc_convert_tools isc_warnings)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

# `isc decode -o x.glb|.gltf|.wrl` goes through the same exporters.
# `isc convert IN OUT` dispatches to the named commands' drivers (tools/tool_drivers.h).
if(TARGET isc_cli)
  target_link_libraries(isc_cli PRIVATE isc_convert_tools nlohmann_json::nlohmann_json)
  target_include_directories(isc_cli PRIVATE ${CMAKE_SOURCE_DIR}/libisc/src)
  # `isc validate --topology`: the CGAL checks of src/validate/topology_check.h.
  target_include_directories(isc_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_definitions(isc_cli PRIVATE ISC_HAVE_CONVERT=1)
endif()
