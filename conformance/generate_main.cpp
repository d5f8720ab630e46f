// isc_conformance_gen OUTDIR: writes OUTDIR/valid/*.isc, OUTDIR/invalid/*.isc
// and OUTDIR/manifest.json, and removes .isc files in those two folders that
// the suite no longer has. Run with OUTDIR = conformance/ to update the
// committed vectors.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <set>

#include "generate.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: isc_conformance_gen OUTDIR\n");
    return 2;
  }
  try {
    const fs::path out = argv[1];
    std::vector<isc::conformance::OutputFile> files = isc::conformance::generate();
    std::set<fs::path> written;
    size_t valid = 0, invalid = 0;
    for (const char* sub : {"valid", "invalid"}) fs::create_directories(out / sub);
    for (const auto& f : files) {
      const fs::path p = out / f.path;
      std::ofstream os(p, std::ios::binary | std::ios::trunc);
      os.write(reinterpret_cast<const char*>(f.bytes.data()), std::streamsize(f.bytes.size()));
      os.close();
      if (!os) {
        std::fprintf(stderr, "isc_conformance_gen: cannot write %s\n", p.string().c_str());
        return 1;
      }
      written.insert(p);
      valid += f.path.rfind("valid/", 0) == 0;
      invalid += f.path.rfind("invalid/", 0) == 0;
    }
    for (const char* sub : {"valid", "invalid"})
      for (const auto& e : fs::directory_iterator(out / sub))
        if (e.path().extension() == ".isc" && !written.count(e.path())) {
          std::printf("removing stale %s\n", e.path().string().c_str());
          fs::remove(e.path());
        }
    std::printf("%zu valid and %zu invalid vectors and manifest.json written to %s\n", valid, invalid,
                out.string().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
