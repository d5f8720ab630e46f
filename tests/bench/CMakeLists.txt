# Benchmarks (not tests): speed and size are measured here, never asserted.
find_package(benchmark REQUIRED)
add_executable(isc_bench bench_codec.cpp)
target_link_libraries(isc_bench PRIVATE isc benchmark::benchmark isc_warnings)
target_include_directories(isc_bench PRIVATE ${CMAKE_SOURCE_DIR}/libisc/src)
target_compile_definitions(isc_bench PRIVATE ISC_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
# Smoke run: the benchmark binary works end to end on a small real volume
# (skips itself when ../shared is absent). Nothing about its timings is checked.
add_test(NAME bench_smoke COMMAND isc_bench --smoke --benchmark_min_time=0.01)

# Converter throughput on large surfaces (export to glTF/OBJ/VRML, transcode back).
if(TARGET isc_convert)
  add_executable(isc_bench_convert bench_convert.cpp)
  target_link_libraries(isc_bench_convert PRIVATE isc_convert benchmark::benchmark isc_warnings)
  target_compile_definitions(isc_bench_convert PRIVATE ISC_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
  add_test(NAME bench_convert_smoke COMMAND isc_bench_convert --smoke --benchmark_min_time=0.01)
endif()
