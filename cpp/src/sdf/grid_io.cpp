// Grid files: little-endian binary, header then float values (docs/sdf.md).
//   char[8] "GRSPDSDF", uint32 version (1), uint32 reserved,
//   int64 dims[3], double origin[3], double h, double bbox_min[3], double bbox_max[3],
//   int64 num_vertices, int64 num_faces, double unreliable_line_fraction,
//   float values[dims[0] * dims[1] * dims[2]] (x fastest)
#include <cmath>
#include <cstring>
#include <fstream>

#include "common/error.hpp"
#include "sdf/grid.hpp"

namespace graspd {
namespace {
constexpr char kMagic[8] = {'G', 'R', 'S', 'P', 'D', 'S', 'D', 'F'};
constexpr uint32_t kVersion = 1;

template <typename T>
void put(std::ofstream& f, const T& v) { f.write(reinterpret_cast<const char*>(&v), sizeof(T)); }
template <typename T>
void get(std::ifstream& f, T& v, const std::string& path) {
  if (!f.read(reinterpret_cast<char*>(&v), sizeof(T)))
    fail(GRASPD_ERR_PARSE, "grid file '", path, "' is truncated");
}
}  // namespace

void save_sdf(const SdfGrid& g, const std::string& path) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) fail(GRASPD_ERR_IO, "cannot write grid file '", path, "'");
  f.write(kMagic, 8);
  put(f, kVersion);
  put(f, uint32_t(0));
  for (int k = 0; k < 3; ++k) put(f, g.dims[k]);
  for (int k = 0; k < 3; ++k) put(f, g.origin[k]);
  put(f, g.h);
  for (int k = 0; k < 3; ++k) put(f, g.bbox_min[k]);
  for (int k = 0; k < 3; ++k) put(f, g.bbox_max[k]);
  put(f, g.num_vertices);
  put(f, g.num_faces);
  put(f, g.unreliable_line_fraction);
  f.write(reinterpret_cast<const char*>(g.values.data()), std::streamsize(g.values.size() * sizeof(float)));
  f.flush();
  if (!f) fail(GRASPD_ERR_IO, "failed writing grid file '", path, "' (disk full?)");
}

SdfGrid load_sdf(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(GRASPD_ERR_IO, "cannot open grid file '", path, "'");
  char magic[8];
  if (!f.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0)
    fail(GRASPD_ERR_PARSE, "'", path, "' is not a graspd grid file (bad magic)");
  uint32_t version, reserved;
  get(f, version, path);
  get(f, reserved, path);
  if (version != kVersion)
    fail(GRASPD_ERR_PARSE, "grid file '", path, "' has version ", version, ", this library reads ", kVersion);
  SdfGrid g;
  for (int k = 0; k < 3; ++k) get(f, g.dims[k], path);
  for (int k = 0; k < 3; ++k) get(f, g.origin[k], path);
  get(f, g.h, path);
  for (int k = 0; k < 3; ++k) get(f, g.bbox_min[k], path);
  for (int k = 0; k < 3; ++k) get(f, g.bbox_max[k], path);
  get(f, g.num_vertices, path);
  get(f, g.num_faces, path);
  get(f, g.unreliable_line_fraction, path);
  for (int k = 0; k < 3; ++k)
    if (g.dims[k] < 2 || g.dims[k] > 4096)
      fail(GRASPD_ERR_PARSE, "grid file '", path, "' has invalid dimensions");
  if (!(g.h > 1e-12) || !std::isfinite(g.h) || !std::isfinite(1.0 / g.h) || !g.origin.allFinite())
    fail(GRASPD_ERR_PARSE, "grid file '", path, "' has an invalid spacing or origin");
  const int64_t n = g.dims[0] * g.dims[1] * g.dims[2];
  if (n > (int64_t(1) << 31) - 1)
    fail(GRASPD_ERR_PARSE, "grid file '", path, "' has more than 2^31 nodes");
  g.values.resize(n);
  if (!f.read(reinterpret_cast<char*>(g.values.data()), std::streamsize(n * sizeof(float))))
    fail(GRASPD_ERR_PARSE, "grid file '", path, "' is truncated");
  for (float v : g.values)
    if (!std::isfinite(v)) fail(GRASPD_ERR_PARSE, "grid file '", path, "' holds non-finite values");
  return g;
}

}  // namespace graspd
