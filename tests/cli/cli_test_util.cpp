#include "cli_test_util.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace isc::clitest {

std::string scratch_dir(const std::string& name) {
  const fs::path dir = fs::path(ISC_CLI_TEST_TMP) / name;
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  return dir.string();
}

std::string test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  return scratch_dir(name);
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_bytes(const std::string& path, const std::string& data) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

bool exists(const std::string& path) {
  std::error_code ec;
  return fs::symlink_status(path, ec).type() != fs::file_type::not_found && !ec;
}

std::vector<std::string> temp_files_in(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp-") != std::string::npos) found.push_back(n);
  }
  return found;
}

namespace {
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}
}  // namespace

RunResult run(const std::string& program, const std::vector<std::string>& args, const std::string& dir) {
  const std::string out = dir + "/.stdout", err = dir + "/.stderr";
  std::string cmd = shell_quote(program);
  for (const std::string& a : args) cmd += " " + shell_quote(a);
  cmd += " </dev/null >" + shell_quote(out) + " 2>" + shell_quote(err);
  RunResult r;
  const int status = std::system(cmd.c_str());
  r.rc = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  r.out = read_bytes(out);
  r.err = read_bytes(err);
  return r;
}

namespace {

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

bool parse_floats(const std::string& s, float* out, int n) {
  const char* p = s.c_str();
  for (int i = 0; i < n; ++i) {
    char* end = nullptr;
    out[i] = std::strtof(p, &end);
    if (end == p) return false;
    p = end;
  }
  while (*p == ' ') ++p;
  return *p == '\0';
}

bool parse_uints(const std::string& s, uint64_t* out, int n) {
  const char* p = s.c_str();
  for (int i = 0; i < n; ++i) {
    while (*p == ' ') ++p;
    if (*p < '0' || *p > '9') return false;
    char* end = nullptr;
    out[i] = std::strtoull(p, &end, 10);
    p = end;
  }
  while (*p == ' ') ++p;
  return *p == '\0';
}

ParsedMesh failed(ParsedMesh m, const std::string& error) {
  m.error = error;
  return m;
}

void close_object(ParsedMesh& m) {
  if (m.objects.empty()) return;
  ParsedObject& o = m.objects.back();
  o.vertices = m.vertex_count() - o.first_vertex;
  o.triangles = m.triangle_count() - o.first_triangle;
}

}  // namespace

ParsedMesh parse_obj(const std::string& text) {
  ParsedMesh m;
  const auto lines = split_lines(text);
  for (size_t n = 0; n < lines.size(); ++n) {
    const std::string& line = lines[n];
    const std::string where = "line " + std::to_string(n + 1) + ": ";
    if (line.empty() || line[0] == '#') continue;
    if (line.compare(0, 2, "o ") == 0) {
      close_object(m);
      ParsedObject o;
      o.name = line.substr(2);
      o.first_vertex = m.vertex_count();
      o.first_triangle = m.triangle_count();
      m.objects.push_back(o);
    } else if (line.compare(0, 2, "v ") == 0) {
      float v[3];
      if (!parse_floats(line.substr(2), v, 3)) return failed(std::move(m), where + "bad vertex");
      m.positions.insert(m.positions.end(), v, v + 3);
    } else if (line.compare(0, 2, "f ") == 0) {
      uint64_t f[3];
      if (!parse_uints(line.substr(2), f, 3)) return failed(std::move(m), where + "bad face");
      for (uint64_t i : f) {
        if (i < 1 || i > m.vertex_count()) return failed(std::move(m), where + "face index out of range");
        m.triangles.push_back(i - 1);
      }
    } else {
      return failed(std::move(m), where + "unexpected line '" + line + "'");
    }
  }
  close_object(m);
  return m;
}

ParsedMesh parse_ply(const std::string& bytes) {
  ParsedMesh m;
  const size_t end = bytes.find("end_header\n");
  if (bytes.compare(0, 4, "ply\n") != 0 || end == std::string::npos) return failed(std::move(m), "no PLY header");
  const size_t data = end + std::strlen("end_header\n");
  const auto lines = split_lines(bytes.substr(0, end));
  uint64_t nv = 0, nf = 0;
  std::string expect =
      "ply|format binary_little_endian 1.0|element vertex|property float x|property float y|property float z|"
      "element face|property list uchar uint vertex_indices|";
  std::string seen;
  for (const std::string& line : lines) {
    if (line.compare(0, 8, "comment ") == 0) {
      std::istringstream in(line.substr(8));
      std::string word, key1, key2, key3, key4;
      ParsedObject o;
      if ((in >> word) && word == "object") {
        if (!(in >> o.name >> key1 >> o.first_vertex >> key2 >> o.vertices >> key3 >> o.first_triangle >> key4 >>
              o.triangles) ||
            key1 != "first_vertex" || key2 != "vertices" || key3 != "first_face" || key4 != "faces") {
          return failed(std::move(m), "bad comment object line");
        }
        m.objects.push_back(o);
      }
      continue;
    }
    if (line.compare(0, 15, "element vertex ") == 0) {
      nv = std::strtoull(line.c_str() + 15, nullptr, 10);
      seen += "element vertex|";
    } else if (line.compare(0, 13, "element face ") == 0) {
      nf = std::strtoull(line.c_str() + 13, nullptr, 10);
      seen += "element face|";
    } else {
      seen += line + "|";
    }
  }
  if (seen != expect) return failed(std::move(m), "unexpected header: " + seen);
  if (bytes.size() - data != 12 * nv + 13 * nf) return failed(std::move(m), "data size does not match the header");
  m.positions.resize(3 * nv);
  if (nv > 0) std::memcpy(m.positions.data(), bytes.data() + data, 12 * nv);  // little-endian host
  const unsigned char* p = reinterpret_cast<const unsigned char*>(bytes.data() + data + 12 * nv);
  for (uint64_t f = 0; f < nf; ++f, p += 13) {
    if (p[0] != 3) return failed(std::move(m), "face without 3 indices");
    for (int k = 0; k < 3; ++k) {
      const uint64_t i = uint64_t(p[1 + 4 * k]) | uint64_t(p[2 + 4 * k]) << 8 | uint64_t(p[3 + 4 * k]) << 16 |
                         uint64_t(p[4 + 4 * k]) << 24;
      if (i >= nv) return failed(std::move(m), "face index out of range");
      m.triangles.push_back(i);
    }
  }
  return m;
}

ParsedMesh parse_off(const std::string& text) {
  ParsedMesh m;
  const auto lines = split_lines(text);
  if (lines.size() < 2 || lines[0] != "OFF") return failed(std::move(m), "no OFF header");
  uint64_t counts[3];
  if (!parse_uints(lines[1], counts, 3)) return failed(std::move(m), "bad counts line");
  if (lines.size() != 2 + counts[0] + counts[1]) return failed(std::move(m), "line count does not match the header");
  for (uint64_t i = 0; i < counts[0]; ++i) {
    float v[3];
    if (!parse_floats(lines[2 + i], v, 3)) return failed(std::move(m), "bad vertex line");
    m.positions.insert(m.positions.end(), v, v + 3);
  }
  for (uint64_t i = 0; i < counts[1]; ++i) {
    uint64_t f[4];
    if (!parse_uints(lines[2 + counts[0] + i], f, 4) || f[0] != 3) return failed(std::move(m), "bad face line");
    for (int k = 1; k < 4; ++k) {
      if (f[k] >= counts[0]) return failed(std::move(m), "face index out of range");
      m.triangles.push_back(f[k]);
    }
  }
  return m;
}

ParsedMesh parse_mesh_file(const std::string& path) {
  const std::string bytes = read_bytes(path);
  const std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  if (ext == ".obj") return parse_obj(bytes);
  if (ext == ".ply") return parse_ply(bytes);
  if (ext == ".off") return parse_off(bytes);
  ParsedMesh m;
  m.error = "unknown extension";
  return m;
}

}  // namespace isc::clitest
