// Grid files: little-endian binary (docs/sdf.md#file-format), version 2:
//   char[8] "GRSPDSDF", uint32 version (2), uint32 reserved (0),
//   int64 dims[3], double origin[3], double h, double bbox_min[3], double bbox_max[3],
//   int64 num_vertices, int64 num_faces, double unreliable_line_fraction,
//   float values[dims[0] * dims[1] * dims[2]] (x fastest),
//   int64 mesh_nv, int64 mesh_nf, double vertices[mesh_nv * 3], int32 faces[mesh_nf * 3],
//   uint32 crc32c of every byte before it.
// Version 1 (no mesh, no checksum) is refused with a message saying how to rebuild it.
#include <cmath>
#include <cstring>
#include <fstream>

#include "common/crc32c.hpp"
#include "common/error.hpp"
#include "sdf/grid.hpp"

namespace graspd {
namespace {
constexpr char kMagic[8] = {'G', 'R', 'S', 'P', 'D', 'S', 'D', 'F'};
constexpr int64_t kHeaderBytes = 144;  // magic to unreliable_line_fraction
static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(Eigen::Vector3i) == 3 * sizeof(int32_t),
              "mesh arrays are written as packed triples");

// Writes and checksums as it goes.
struct Writer {
  std::ofstream f;
  uint32_t crc = 0;
  void bytes(const void* p, size_t n) {
    f.write(static_cast<const char*>(p), std::streamsize(n));
    crc = crc32c(p, n, crc);
  }
  template <typename T>
  void put(const T& v) { bytes(&v, sizeof(T)); }
};

// Reads, checksums as it goes, and refuses to read past the file's end.
struct Reader {
  std::ifstream f;
  const std::string& path;
  int64_t size = 0, pos = 0;
  uint32_t crc = 0;
  [[noreturn]] void truncated() const {
    fail(GRASPD_ERR_PARSE, "grid file '", path, "' is truncated or corrupt (", size,
         " bytes, its header describes a different length): rebuild it");
  }
  void need(int64_t n) const {
    if (n < 0 || n > size - pos) truncated();
  }
  void bytes(void* p, int64_t n) {
    need(n);
    if (!f.read(static_cast<char*>(p), std::streamsize(n))) truncated();
    pos += n;
    crc = crc32c(p, size_t(n), crc);
  }
  template <typename T>
  void get(T& v) { bytes(&v, sizeof(T)); }
};
}  // namespace

void save_sdf(const SdfGrid& g, const TriMesh& mesh, const std::string& path) {
  Writer w{std::ofstream(path, std::ios::binary | std::ios::trunc)};
  if (!w.f) fail(GRASPD_ERR_IO, "cannot write grid file '", path, "'");
  w.bytes(kMagic, 8);
  w.put(kGridFileVersion);
  w.put(uint32_t(0));
  for (int k = 0; k < 3; ++k) w.put(g.dims[k]);
  for (int k = 0; k < 3; ++k) w.put(g.origin[k]);
  w.put(g.h);
  for (int k = 0; k < 3; ++k) w.put(g.bbox_min[k]);
  for (int k = 0; k < 3; ++k) w.put(g.bbox_max[k]);
  w.put(g.num_vertices);
  w.put(g.num_faces);
  w.put(g.unreliable_line_fraction);
  w.bytes(g.values.data(), g.values.size() * sizeof(float));
  w.put(int64_t(mesh.vertices.size()));
  w.put(int64_t(mesh.faces.size()));
  w.bytes(mesh.vertices.data(), mesh.vertices.size() * sizeof(Vec3));
  w.bytes(mesh.faces.data(), mesh.faces.size() * sizeof(Eigen::Vector3i));
  const uint32_t crc = w.crc;
  w.put(crc);
  w.f.flush();
  if (!w.f) fail(GRASPD_ERR_IO, "failed writing grid file '", path, "' (disk full?)");
}

SdfGrid load_sdf(const std::string& path, TriMesh* mesh_out) {
  Reader r{std::ifstream(path, std::ios::binary | std::ios::ate), path};
  if (!r.f) fail(GRASPD_ERR_IO, "cannot open grid file '", path, "'");
  r.size = int64_t(r.f.tellg());
  r.f.seekg(0);
  char magic[8];
  if (r.size < 8 || !r.f.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0)
    fail(GRASPD_ERR_PARSE, "'", path, "' is not a graspd grid file (bad magic: corrupt, or another kind of file)");
  r.pos = 8;
  r.crc = crc32c(magic, 8);
  uint32_t version, reserved;
  r.get(version);
  r.get(reserved);
  if (version == 1)
    fail(GRASPD_ERR_PARSE, "grid file '", path, "' has format version 1 (no checksum, no mesh), this library reads "
         "version ", kGridFileVersion, ": rebuild it from its mesh (Object.from_mesh(mesh, scale, resolution, "
         "padding).save(path), or graspd_cli sdf build MESH -o FILE)");
  if (version != kGridFileVersion)
    fail(GRASPD_ERR_PARSE, "grid file '", path, "' has format version ", version, " (corrupt, or from another graspd), "
         "this library reads version ", kGridFileVersion);
  SdfGrid g;
  for (int k = 0; k < 3; ++k) r.get(g.dims[k]);
  for (int k = 0; k < 3; ++k) r.get(g.origin[k]);
  r.get(g.h);
  for (int k = 0; k < 3; ++k) r.get(g.bbox_min[k]);
  for (int k = 0; k < 3; ++k) r.get(g.bbox_max[k]);
  r.get(g.num_vertices);
  r.get(g.num_faces);
  r.get(g.unreliable_line_fraction);
  for (int k = 0; k < 3; ++k)
    if (g.dims[k] < 2 || g.dims[k] > 4096)
      fail(GRASPD_ERR_PARSE, "grid file '", path, "' has invalid dimensions (corrupt?)");
  const int64_t n = g.dims[0] * g.dims[1] * g.dims[2];
  if (n > (int64_t(1) << 31) - 1) fail(GRASPD_ERR_PARSE, "grid file '", path, "' has more than 2^31 nodes");
  r.need(n * int64_t(sizeof(float)) + 2 * int64_t(sizeof(int64_t)) + int64_t(sizeof(uint32_t)));  // before allocating
  g.values.resize(n);
  r.bytes(g.values.data(), n * int64_t(sizeof(float)));
  int64_t nv, nf;
  r.get(nv);
  r.get(nf);
  const int64_t left = r.size - r.pos - int64_t(sizeof(uint32_t));
  if (nv < 0 || nf < 0 || nv > left / 24 || nf > left / 12 || nv * 24 + nf * 12 != left) r.truncated();
  TriMesh mesh;
  mesh.vertices.resize(size_t(nv));
  mesh.faces.resize(size_t(nf));
  r.bytes(mesh.vertices.data(), nv * int64_t(sizeof(Vec3)));
  r.bytes(mesh.faces.data(), nf * int64_t(sizeof(Eigen::Vector3i)));
  const uint32_t computed = r.crc;
  uint32_t stored;
  r.get(stored);
  if (stored != computed)
    fail(GRASPD_ERR_PARSE, "grid file '", path, "' is corrupt: its CRC-32C checksum does not match its contents "
         "(stored ", stored, ", computed ", computed, "): rebuild it");
  // The checksum passed: what follows catches files written wrongly, not damaged ones.
  if (!(g.h > 1e-12) || !std::isfinite(g.h) || !std::isfinite(1.0 / g.h) || !g.origin.allFinite())
    fail(GRASPD_ERR_PARSE, "grid file '", path, "' has an invalid spacing or origin");
  for (float v : g.values)
    if (!std::isfinite(v)) fail(GRASPD_ERR_PARSE, "grid file '", path, "' holds non-finite values");
  for (const Vec3& v : mesh.vertices)
    if (!v.allFinite()) fail(GRASPD_ERR_PARSE, "grid file '", path, "' holds a non-finite mesh vertex");
  for (const Eigen::Vector3i& f : mesh.faces)
    for (int k = 0; k < 3; ++k)
      if (f[k] < 0 || int64_t(f[k]) >= nv)
          fail(GRASPD_ERR_PARSE, "grid file '", path, "' holds a mesh face with a vertex index out of range");
  if (mesh_out) *mesh_out = std::move(mesh);
  return g;
}

}  // namespace graspd
