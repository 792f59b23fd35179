// Grid files (sdf/grid_io.cpp): CRC-32C against published vectors, the round trip with the
// mesh, and that no damaged file loads: random single-byte changes, truncations, appended bytes.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "check.hpp"
#include "common/crc32c.hpp"
#include "common/error.hpp"
#include "common/rng.hpp"
#include "sdf/grid.hpp"

using namespace graspd;

static std::string temp_path(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string("graspd_") + std::to_string(getpid()) + "_" + name))
      .string();
}

static std::vector<char> read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(f), {});
}

static void write_all(const std::string& path, const std::vector<char>& b, size_t n) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(b.data(), std::streamsize(n));
}

// Refused with GRASPD_ERR_PARSE and a message naming the file and saying what is wrong with it.
static bool refused(const std::string& path) {
  try {
    load_sdf(path);
  } catch (const Error& e) {
    const std::string m = e.what();
    return e.status() == GRASPD_ERR_PARSE && m.find(path) != std::string::npos &&
           (m.find("corrupt") != std::string::npos || m.find("version 1") != std::string::npos);
  }
  return false;
}

TEST(crc32c_reference_vectors) {
  // RFC 3720 appendix B.4 and the usual check value.
  const std::string digits = "123456789";
  CHECK(crc32c(digits.data(), digits.size()) == 0xE3069283u);
  unsigned char b[32];
  for (int i = 0; i < 32; ++i) b[i] = 0;
  CHECK(crc32c(b, 32) == 0x8A9136AAu);
  for (int i = 0; i < 32; ++i) b[i] = 0xFF;
  CHECK(crc32c(b, 32) == 0x62A8AB43u);
  for (int i = 0; i < 32; ++i) b[i] = (unsigned char)i;
  CHECK(crc32c(b, 32) == 0x46DD794Eu);
  for (int i = 0; i < 32; ++i) b[i] = (unsigned char)(31 - i);
  CHECK(crc32c(b, 32) == 0x113FDB5Cu);
  CHECK(crc32c(b, 0) == 0u);
  // Extending over pieces of every length (the 8-byte and the 1-byte paths) equals one call.
  Rng rng(7);
  std::vector<unsigned char> data(1000);
  for (auto& c : data) c = (unsigned char)(rng.next() >> 56);
  const uint32_t whole = crc32c(data.data(), data.size());
  int mismatches = 0;
  for (size_t cut = 0; cut <= 40; ++cut) {
    const uint32_t a = crc32c(data.data(), cut);
    mismatches += crc32c(data.data() + cut, data.size() - cut, a) != whole;
  }
  CHECK(mismatches == 0);
}

TEST(roundtrip_keeps_grid_and_mesh) {
  const TriMesh m = make_box(Vec3(0.03, 0.02, 0.01));
  const SdfGrid g = build_sdf(m, 16, 0.005);
  const std::string path = temp_path("roundtrip.sdf");
  save_sdf(g, m, path);
  TriMesh m2;
  const SdfGrid h = load_sdf(path, &m2);
  CHECK(h.values == g.values && h.h == g.h && h.origin == g.origin);
  CHECK(h.bbox_min == g.bbox_min && h.bbox_max == g.bbox_max);
  CHECK(h.num_vertices == g.num_vertices && h.num_faces == g.num_faces);
  CHECK(m2.vertices == m.vertices && m2.faces == m.faces);
  // A grid without a mesh (0, 0) is valid too.
  save_sdf(g, TriMesh{}, path);
  TriMesh m3 = m;
  load_sdf(path, &m3);
  CHECK(m3.vertices.empty() && m3.faces.empty());
  std::filesystem::remove(path);
}

TEST(version_1_is_refused_with_how_to_rebuild) {
  const TriMesh m = make_box(Vec3(0.03, 0.02, 0.01));
  const std::string path = temp_path("v1.sdf");
  save_sdf(build_sdf(m, 16, 0.005), m, path);
  std::vector<char> b = read_all(path);
  b[8] = 1;  // version field (a real version-1 file has no mesh and no checksum either)
  write_all(path, b, b.size());
  std::string msg;
  try {
    load_sdf(path);
  } catch (const Error& e) {
    msg = e.what();
  }
  CHECK_MSG(msg.find("version 1") != std::string::npos && msg.find("rebuild") != std::string::npos &&
                msg.find("from_mesh") != std::string::npos, msg);
  std::filesystem::remove(path);
}

TEST(every_damaged_file_is_refused) {
  const TriMesh m = make_box(Vec3(0.03, 0.02, 0.01));
  const std::string path = temp_path("damaged.sdf");
  save_sdf(build_sdf(m, 16, 0.005), m, path);
  const std::vector<char> good = read_all(path);
  Rng rng(20261216);
  int flips = 0, flips_refused = 0, cuts = 0, cuts_refused = 0;
  for (int t = 0; t < 600; ++t) {  // one byte changed (xor with 1..255) at a random position
    std::vector<char> b = good;
    const size_t pos = size_t(rng.next() % b.size());
    b[pos] = char(b[pos] ^ char(1 + rng.next() % 255));
    write_all(path, b, b.size());
    ++flips;
    flips_refused += refused(path);
  }
  for (int t = 0; t < 200; ++t) {  // cut at a random length, including 0 and the checksum's bytes
    const size_t n = t < 4 ? good.size() - 1 - size_t(t) : size_t(rng.next() % good.size());
    write_all(path, good, n);
    ++cuts;
    cuts_refused += refused(path);
  }
  std::vector<char> longer = good;
  longer.push_back(0);
  write_all(path, longer, longer.size());
  const bool appended_refused = refused(path);
  write_all(path, good, good.size());
  bool intact_loads = true;
  try {
    load_sdf(path);
  } catch (const Error&) {
    intact_loads = false;
  }
  std::printf("    %d of %d single-byte changes and %d of %d truncations refused (file of %zu bytes)\n",
              flips_refused, flips, cuts_refused, cuts, good.size());
  CHECK(flips_refused == flips);
  CHECK(cuts_refused == cuts);
  CHECK(appended_refused);
  CHECK(intact_loads);
  std::filesystem::remove(path);
}

TEST_MAIN("grid_io")
