// Helpers for the CLI and mesh-writer tests: scratch folders, running the
// `isc` binary, and small parsers for the OBJ / PLY / OFF files it writes.
#ifndef ISC_TESTS_CLI_TEST_UTIL_H
#define ISC_TESTS_CLI_TEST_UTIL_H

#include <cstdint>
#include <string>
#include <vector>

namespace isc::clitest {

// A fresh folder ISC_CLI_TEST_TMP/<name> (emptied first), kept after the test
// for inspection.
std::string scratch_dir(const std::string& name);
// The scratch folder of the running GoogleTest test.
std::string test_dir();

std::string read_bytes(const std::string& path);
void write_bytes(const std::string& path, const std::string& data);
bool exists(const std::string& path);
// Names in `dir` that contain ".tmp-" (left-over temporary files).
std::vector<std::string> temp_files_in(const std::string& dir);

struct RunResult {
  int rc = -1;  // exit status, or -1 when the process did not exit normally
  std::string out, err;
};
// Runs `program` with `args` (each quoted for the shell), stdin from
// /dev/null, stdout and stderr captured through files in `dir`.
RunResult run(const std::string& program, const std::vector<std::string>& args, const std::string& dir);

// A parsed mesh file: positions, triangles (0-based) and object names with
// their first vertex / vertex count / first triangle / triangle count.
struct ParsedObject {
  std::string name;
  size_t first_vertex = 0, vertices = 0, first_triangle = 0, triangles = 0;
};
struct ParsedMesh {
  std::string error;  // empty on success
  std::vector<float> positions;
  std::vector<uint64_t> triangles;
  std::vector<ParsedObject> objects;
  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return triangles.size() / 3; }
};
ParsedMesh parse_obj(const std::string& text);
ParsedMesh parse_ply(const std::string& bytes);  // binary_little_endian 1.0, as written by libisc
ParsedMesh parse_off(const std::string& text);
ParsedMesh parse_mesh_file(const std::string& path);  // by extension

}  // namespace isc::clitest

#endif  // ISC_TESTS_CLI_TEST_UTIL_H
