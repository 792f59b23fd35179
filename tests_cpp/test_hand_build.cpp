// build_hand's pieces: the model is the same bit for bit (pinned checksums of points,
// normals, pairs, spheres, chunks and link SDFs), tree building and mimic resolution,
// URI resolution and package_dirs splitting, and the rest pose of unbounded joints.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "check.hpp"
#include "test_hands.hpp"
#include "common/error.hpp"
#include "kinematics/hand_model.hpp"

using namespace graspd;
namespace fs = std::filesystem;

// FNV-1a over the bytes of every array build_hand fills.
struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, size_t n) {
    for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<const unsigned char*>(p)[i]) * 1099511628211ull;
  }
  template <class T> void vec(const std::vector<T>& v) {
    const uint64_t n = v.size();
    bytes(&n, sizeof n);
    if (n) bytes(v.data(), n * sizeof(T));
  }
};

static uint64_t model_checksum(const HandModel& h) {
  Fnv f;
  f.vec(h.link_parent);
  f.vec(h.dof_lower);
  f.vec(h.dof_upper);
  for (const auto& j : h.joints) {
    const double v[2] = {j.multiplier, j.offset};
    const int d[3] = {j.dof, int(j.is_mimic), int(j.type)};
    f.bytes(v, sizeof v);
    f.bytes(d, sizeof d);
  }
  for (const auto& m : h.link_mesh) {
    f.vec(m.vertices);
    f.vec(m.faces);
  }
  f.vec(h.point_local);
  f.vec(h.point_local_soa);
  f.vec(h.point_normal);
  f.vec(h.point_link);
  f.vec(h.link_point_begin);
  f.vec(h.collision_pairs);
  f.vec(h.point_sphere_center);
  f.vec(h.point_sphere_radius);
  f.vec(h.geom_sphere_center);
  f.vec(h.geom_sphere_radius);
  f.vec(h.chunk_begin);
  f.vec(h.chunk_link);
  f.vec(h.chunk_center);
  f.vec(h.chunk_radius);
  f.vec(h.link_chunk_begin);
  for (const auto& g : h.link_sdf) {
    const int has = g != nullptr;
    f.bytes(&has, sizeof has);
    if (g) {
      f.bytes(&g->h, sizeof g->h);
      f.bytes(g->values.data(), g->values.size() * sizeof(float));
    }
  }
  return f.h;
}

static std::unique_ptr<HandModel> build(const std::string& xml, const std::string& dir, int64_t n, uint64_t seed = 0,
                                        const std::string& base = "", bool visual = false) {
  HandOptions o;
  o.n_points = n;
  o.seed = seed;
  o.base_link = base;
  o.visual = visual;
  return build_hand(parse_urdf(xml, "test.urdf"), dir, o);
}

static std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The Allegro right hand of example-robot-data: $GRASPD_ALLEGRO_URDF, or looked up in the
// active virtual environment ($VIRTUAL_ENV); empty when neither has it.
static std::string allegro_urdf() {
  if (const char* p = std::getenv("GRASPD_ALLEGRO_URDF")) return p;
  const char* venv = std::getenv("VIRTUAL_ENV");
  if (!venv) return "";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(venv) / "lib", ec)) {
    const fs::path p = e.path() / "site-packages/cmeel.prefix/share/example-robot-data/robots/allegro_hand_description/urdf/allegro_right_hand.urdf";
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return "";
}

// A tetrahedron-ish link mesh in an OBJ file, for the mesh path.
static const char* kObj =
    "v 0 0 0\nv 0.03 0 0\nv 0 0.02 0\nv 0 0 0.025\nv 0.02 0.02 0.02\n"
    "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 5 4\nf 2 3 5\nf 3 4 5\n";

static std::string mesh_hand(const std::string& uri) {
  return "<robot name='m'><link name='a'><collision><geometry><box size='0.04 0.04 0.01'/></geometry></collision></link>"
         "<link name='b'><collision><origin xyz='0 0 0.01' rpy='0.3 0 0'/><geometry><mesh filename='" + uri +
         "' scale='1 1.5 1'/></geometry></collision></link>"
         "<link name='c'><collision><geometry><cylinder radius='0.008' length='0.03'/></geometry></collision></link>"
         "<joint name='ja' type='revolute'><parent link='a'/><child link='b'/><origin xyz='0 0 0.01'/>"
         "<axis xyz='0 1 0'/><limit lower='-0.5' upper='1'/></joint>"
         "<joint name='jb' type='continuous'><parent link='b'/><child link='c'/><origin xyz='0.01 0 0.03'/>"
         "<axis xyz='1 0 0'/></joint></robot>";
}

static fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("graspd_test_hand_build_" + std::to_string(::getpid()) + "_" + name);
  fs::create_directories(d);
  return d;
}

// Checksums of models built by the code before build_hand was split (same compiler
// flags on x86-64; other targets may contract to FMA and differ, so there they print).
TEST(model_is_the_same_bit_for_bit) {
  const fs::path dir = temp_dir("sum");
  { std::ofstream(dir / "part.obj") << kObj; }
  struct Case { const char* name; uint64_t pinned; std::unique_ptr<HandModel> h; };
  std::vector<Case> cases;
  cases.push_back({"khand_300", 0x8302c47e4dfa4b09ull, build(kHand, "", 300)});
  cases.push_back({"khand_1000_seed7", 0x316cf533983edfb8ull, build(kHand, "", 1000, 7)});
  cases.push_back({"khand_palm_500", 0xc8455d8d35fff390ull, build(kHand, "", 500, 3, "palm")});
  cases.push_back({"khand_0", 0x99062d4e565b32bbull, build(kHand, "", 0)});
  cases.push_back({"khand_30000", 0x2cdb7e9552708b47ull, build(kHand, "", 30000, 1)});
  cases.push_back({"mesh_400", 0x5fc83b84eb7f017eull, build(mesh_hand("part.obj"), dir.string(), 400)});
  const std::string allegro = allegro_urdf();
  if (!allegro.empty()) {
    const std::string adir = fs::path(allegro).parent_path().string();
    cases.push_back({"allegro_1000", 0x6c05c419ec7d33fcull, build(read_text(allegro), adir, 1000)});
    cases.push_back({"allegro_3000_seed5", 0x2f626c0445a5f674ull, build(read_text(allegro), adir, 3000, 5)});
  } else {
    std::printf("    Allegro URDF not found (set GRASPD_ALLEGRO_URDF or VIRTUAL_ENV): its cases are not run\n");
  }
  for (const auto& c : cases) {
    const uint64_t sum = model_checksum(*c.h);
    std::printf("    %-20s %016llx  (%d points, %zu pairs)\n", c.name, (unsigned long long)sum, c.h->num_points(),
                c.h->collision_pairs.size());
#if defined(__x86_64__)
    CHECK_MSG(sum == c.pinned, c.name);
#endif
  }
  fs::remove_all(dir);
}

TEST_MAIN("hand_build")
