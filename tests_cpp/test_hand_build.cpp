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
#include "kinematics/fk.hpp"
#include "kinematics/hand_model.hpp"
#include "kinematics/hand_tree.hpp"
#include "kinematics/resolve_uri.hpp"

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
// virtual environment $VIRTUAL_ENV, else ./.venv (ctest runs in the source tree, where the
// README puts it); empty when none has it.
static std::string allegro_urdf() {
  if (const char* p = std::getenv("GRASPD_ALLEGRO_URDF")) return p;
  std::vector<fs::path> venvs;
  if (const char* v = std::getenv("VIRTUAL_ENV")) venvs.push_back(v);
  venvs.push_back(".venv");
  std::error_code ec;
  for (const fs::path& venv : venvs)
    for (const auto& e : fs::directory_iterator(venv / "lib", ec)) {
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
    // Repinned when the self-collision pair rule changed (docs/kinematics.md): the Allegro hand
    // keeps one more pair, palm_link-link_13.0 (both directions), that touches at the rest pose
    // only; without it the 3000-point model is the one pinned before, bit for bit (_old). (With
    // 1000 points the old rule, which probed with the contact points, also kept other pairs.)
    cases.push_back({"allegro_1000", 0xb1f847201a37aebbull, build(read_text(allegro), adir, 1000)});
    cases.push_back({"allegro_3000_seed5", 0xccc6a622b8abba4eull, build(read_text(allegro), adir, 3000, 5)});
    HandOptions o;
    o.remove_collision_pairs = {{"palm_link", "link_13.0"}};
    o.n_points = 3000, o.seed = 5;
    cases.push_back({"allegro_3000_s5_old", 0x2f626c0445a5f674ull, build_hand(parse_urdf(read_text(allegro), "a"), adir, o)});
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

// The same mesh reached by a relative path, file://, and package:// gives the same model.
TEST(mesh_uris_give_the_same_model) {
  const fs::path dir = temp_dir("uris");
  fs::create_directories(dir / "mypkg_hb" / "meshes");
  { std::ofstream(dir / "mypkg_hb" / "meshes" / "part.obj") << kObj; }
  const uint64_t rel = model_checksum(*build(mesh_hand("mypkg_hb/meshes/part.obj"), dir.string(), 200));
  const uint64_t file = model_checksum(*build(mesh_hand("file://" + (dir / "mypkg_hb/meshes/part.obj").string()), "", 200));
  HandOptions o;
  o.n_points = 200;
  o.package_dirs = {dir.string()};
  const uint64_t pkg = model_checksum(*build_hand(parse_urdf(mesh_hand("package://mypkg_hb/meshes/part.obj"), "t"), "", o));
  CHECK(rel == file && rel == pkg);
  fs::remove_all(dir);
}

TEST(split_package_dirs) {
  using V = std::vector<std::string>;
  CHECK(split_package_dirs("a:b;c") == V({"a", "b", "c"}));
  CHECK(split_package_dirs("::/x/y;;z:") == V({"/x/y", "z"}));
  CHECK(split_package_dirs("/one/dir") == V({"/one/dir"}));
  CHECK(split_package_dirs("").empty());
  CHECK(split_package_dirs(":;:").empty());
  CHECK(split_package_dirs(" a : b") == V({" a ", " b"}));  // no trimming: spaces are part of names
}

static std::string uri_error(const std::string& uri, const std::string& dir, const std::vector<std::string>& dirs) {
  try {
    resolve_uri(uri, dir, dirs);
  } catch (const Error& e) {
    return std::to_string(int(e.status())) + ":" + e.what();
  }
  return "no error";
}

TEST(resolve_uri) {
  const fs::path t = temp_dir("resolve");
  const std::string pkg = "graspd_test_pkg_" + std::to_string(::getpid());
  auto touch = [](const fs::path& p) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << "x";
  };
  touch(t / "holder" / pkg / "meshes/a.stl");             // d/pkg/rest
  touch(t / "prefix" / "share" / pkg / "meshes/a.stl");   // d/share/pkg/rest
  touch(t / "second" / pkg / "meshes/a.stl");
  touch(t / "tree" / pkg / "meshes/b.stl");                // beside the URDF's folders
  fs::create_directories(t / "tree" / pkg / "urdf");
  const std::string uri = "package://" + pkg + "/meshes/a.stl";
  // Plain paths: absolute as they are, relative to urdf_dir, file:// stripped; not checked.
  CHECK(resolve_uri("/abs/m.stl", "/some/dir", {}) == "/abs/m.stl");
  CHECK(resolve_uri("meshes/m.stl", "/some/dir", {}) == "/some/dir/meshes/m.stl");
  CHECK(resolve_uri("meshes/m.stl", "", {}) == "meshes/m.stl");
  CHECK(resolve_uri("file:///abs/m.stl", "/some/dir", {}) == "/abs/m.stl");
  CHECK(resolve_uri("file://rel/m.stl", "/some/dir", {}) == "/some/dir/rel/m.stl");
  // package://: a folder holding the package, the package itself, a prefix with share/.
  CHECK(resolve_uri(uri, "", {(t / "holder").string()}) == (t / "holder" / pkg / "meshes/a.stl").string());
  CHECK(resolve_uri(uri, "", {(t / "holder" / pkg).string()}) == (t / "holder" / pkg / "meshes/a.stl").string());
  CHECK(resolve_uri(uri, "", {(t / "prefix").string()}) == (t / "prefix" / "share" / pkg / "meshes/a.stl").string());
  // First match wins; folders without the file are passed over.
  CHECK(resolve_uri(uri, "", {(t / "tree").string(), (t / "second").string(), (t / "holder").string()}) ==
        (t / "second" / pkg / "meshes/a.stl").string());
  // ROS_PACKAGE_PATH (split like package_dirs) comes after package_dirs.
  ::setenv("ROS_PACKAGE_PATH", ("/nonexistent:" + (t / "prefix").string()).c_str(), 1);
  CHECK(resolve_uri(uri, "", {}) == (t / "prefix" / "share" / pkg / "meshes/a.stl").string());
  CHECK(resolve_uri(uri, "", {(t / "second").string()}) == (t / "second" / pkg / "meshes/a.stl").string());
  ::unsetenv("ROS_PACKAGE_PATH");
  // Last resort: the package folder at or above the URDF's folder.
  const std::string b = "package://" + pkg + "/meshes/b.stl";
  CHECK(resolve_uri(b, (t / "tree" / pkg / "urdf").string(), {}) == (t / "tree" / pkg / "meshes/b.stl").string());
  CHECK(resolve_uri(b, (t / "tree").string(), {}) == (t / "tree" / pkg / "meshes/b.stl").string());
  // Not found: GRASPD_ERR_IO naming the package.
  const std::string e = uri_error("package://" + pkg + "_missing/m.stl", "", {(t / "holder").string()});
  std::printf("    %s\n", e.c_str());
  CHECK(e.rfind(std::to_string(int(GRASPD_ERR_IO)) + ":", 0) == 0);
  CHECK(e.find("package '" + pkg + "_missing' not found") != std::string::npos);
  CHECK(uri_error(b, "", {(t / "holder").string()}).find("not found") != std::string::npos);  // b.stl only in tree/
  fs::remove_all(t);
}

static const char* kMimic = R"(<robot name='m'>
  <link name='a'/><link name='b'/><link name='c'/><link name='d'/>
  <joint name='j1' type='revolute'><parent link='a'/><child link='b'/><limit lower='-1' upper='1'/></joint>
  <joint name='j2' type='revolute'><parent link='b'/><child link='c'/><limit lower='-1' upper='1'/>
    <mimic joint='j1' multiplier='3' offset='0.5'/></joint>
  <joint name='j3' type='prismatic'><parent link='a'/><child link='d'/><limit lower='0' upper='1'/>
    <mimic joint='j2' multiplier='-2' offset='0.25'/></joint>
</robot>)";

static std::string mimic_error(const std::string& xml, int j) {
  try {
    const UrdfModel u = parse_urdf(xml, "t");
    resolve_mimic(u, UrdfIndex(u), j);
  } catch (const Error& e) {
    return std::to_string(int(e.status())) + ":" + e.what();
  }
  return "no error";
}

TEST(mimic_resolution) {
  const UrdfModel u = parse_urdf(kMimic, "t");
  const UrdfIndex idx(u);
  const MimicDriver m0 = resolve_mimic(u, idx, 0), m1 = resolve_mimic(u, idx, 1), m2 = resolve_mimic(u, idx, 2);
  CHECK(m0.driver == 0 && m0.multiplier == 1 && m0.offset == 0);
  CHECK(m1.driver == 0 && m1.multiplier == 3 && m1.offset == 0.5);
  // j3 = -2 (3 j1 + 0.5) + 0.25 = -6 j1 - 0.75
  CHECK(m2.driver == 0 && m2.multiplier == -6 && m2.offset == -0.75);
  const std::string invalid = std::to_string(int(GRASPD_ERR_INVALID_MODEL)) + ":";
  const std::string ghost = mimic_error(std::string(kMimic).replace(std::string(kMimic).find("joint='j1' multiplier"), 10, "joint='zz'"), 1);
  std::printf("    %s\n", ghost.c_str());
  CHECK(ghost == invalid + "joint 'j2' mimics joint 'zz', which does not exist");
  // Through the chain, j3 -> j2 -> (missing): the message names the joint of the chain that breaks.
  const std::string ghost3 = mimic_error(std::string(kMimic).replace(std::string(kMimic).find("joint='j1' multiplier"), 10, "joint='zz'"), 2);
  CHECK(ghost3 == invalid + "joint 'j2' mimics joint 'zz', which does not exist");
  // A prefix slip (xacro: 'index_q1' for 'Right_index_q1') and a typo name the joint probably meant.
  const char* slip = R"(<robot name='m'><link name='a'/><link name='b'/><link name='c'/><link name='d'/>
    <joint name='Right_index_q1' type='revolute'><parent link='a'/><child link='b'/><limit lower='-1' upper='1'/></joint>
    <joint name='Right_index_q2' type='revolute'><parent link='b'/><child link='c'/><limit lower='-1' upper='1'/>
      <mimic joint='index_q1'/></joint>
    <joint name='Right_index_q3' type='revolute'><parent link='c'/><child link='d'/><limit lower='-1' upper='1'/>
      <mimic joint='Rigth_index_q2'/></joint>
    </robot>)";
  CHECK(mimic_error(slip, 1) ==
        invalid + "joint 'Right_index_q2' mimics joint 'index_q1', which does not exist (did you mean 'Right_index_q1'?)");
  CHECK(mimic_error(slip, 2) == invalid +
        "joint 'Right_index_q3' mimics joint 'Rigth_index_q2', which does not exist (did you mean 'Right_index_q2'?)");
  // Both hands of a robot slipped the same way (alex_psyonic_hands.urdf): the guess is the
  // joint on the referrer's side, whichever comes first in the file.
  const char* two = R"(<robot name='m'><link name='r'/><link name='a'/><link name='b'/><link name='c'/><link name='d'/>
    <joint name='Left_index_q1' type='revolute'><parent link='r'/><child link='a'/><limit lower='-1' upper='1'/></joint>
    <joint name='Left_index_q2' type='revolute'><parent link='a'/><child link='b'/><limit lower='-1' upper='1'/>
      <mimic joint='index_q1'/></joint>
    <joint name='Right_index_q1' type='revolute'><parent link='r'/><child link='c'/><limit lower='-1' upper='1'/></joint>
    <joint name='Right_index_q2' type='revolute'><parent link='c'/><child link='d'/><limit lower='-1' upper='1'/>
      <mimic joint='index_q1'/></joint>
    </robot>)";
  CHECK(mimic_error(two, 1) ==
        invalid + "joint 'Left_index_q2' mimics joint 'index_q1', which does not exist (did you mean 'Left_index_q1'?)");
  CHECK(mimic_error(two, 3) ==
        invalid + "joint 'Right_index_q2' mimics joint 'index_q1', which does not exist (did you mean 'Right_index_q1'?)");
  const char* cycle = R"(<robot name='m'><link name='a'/><link name='b'/><link name='c'/>
    <joint name='j1' type='revolute'><parent link='a'/><child link='b'/><limit lower='-1' upper='1'/><mimic joint='j2'/></joint>
    <joint name='j2' type='revolute'><parent link='b'/><child link='c'/><limit lower='-1' upper='1'/><mimic joint='j1'/></joint>
    </robot>)";
  CHECK(mimic_error(cycle, 0) == invalid + "mimic joints form a cycle at joint 'j1'");
  const char* fixed = R"(<robot name='m'><link name='a'/><link name='b'/><link name='c'/>
    <joint name='j1' type='fixed'><parent link='a'/><child link='b'/></joint>
    <joint name='j2' type='revolute'><parent link='b'/><child link='c'/><limit lower='-1' upper='1'/><mimic joint='j1'/></joint>
    </robot>)";
  CHECK(mimic_error(fixed, 1) == invalid + "joint 'j2' mimics fixed joint 'j1'");
  // In a hand: the driver must be inside the subtree (cut below j1, j2 loses its driver).
  HandOptions o;
  o.n_points = 0;
  o.base_link = "b";
  std::string msg;
  try {
    build_hand(u, "", o);
  } catch (const Error& e) {
    msg = e.what();
  }
  CHECK(msg == "joint 'j2' mimics joint 'j1', which is outside the hand below base_link");
}

TEST(tree_order_and_urdf_links) {
  const UrdfModel u = parse_urdf(kHand, "t");
  HandModel h;
  const std::vector<int> urdf_link = build_hand_tree(u, "", h);
  CHECK(int(urdf_link.size()) == h.num_links() && h.num_links() == 8);
  for (int k = 0; k < h.num_links(); ++k) CHECK(u.links[size_t(urdf_link[size_t(k)])].name == h.link_names[size_t(k)]);
  // Breadth first: depth never decreases along the order.
  auto depth = [&](int l) { int d = 0; for (; h.link_parent[size_t(l)] >= 0; l = h.link_parent[size_t(l)]) ++d; return d; };
  for (int k = 1; k < h.num_links(); ++k) CHECK(h.link_parent[size_t(k)] < k && depth(k) >= depth(k - 1));
  CHECK(h.num_dofs() == 3 && int(h.joints.size()) == h.num_links() - 1);
  // Duplicates and dangling links are caught by the index.
  std::string msg;
  try {
    UrdfIndex(parse_urdf("<robot name='x'><link name='a'/><link name='a'/></robot>", "t"));
  } catch (const Error& e) {
    msg = e.what();
  }
  CHECK(msg == "URDF defines link 'a' twice");
}

// A hand of primitives whose only dof is continuous: the rest pose is 0 and finite, and
// so is everything built at it (points, pairs, spheres).
TEST(continuous_joint_rest_pose) {
  const char* xml = R"(<robot name='c'>
    <link name='palm'><collision><geometry><box size='0.04 0.04 0.01'/></geometry></collision></link>
    <link name='wheel'><collision><geometry><cylinder radius='0.01' length='0.005'/></geometry></collision></link>
    <link name='tip'><collision><geometry><sphere radius='0.005'/></geometry></collision></link>
    <joint name='spin' type='continuous'><parent link='palm'/><child link='wheel'/><origin xyz='0 0 0.02'/><axis xyz='0 0 1'/></joint>
    <joint name='bend' type='revolute'><parent link='wheel'/><child link='tip'/><origin xyz='0.02 0 0'/><axis xyz='0 1 0'/>
      <limit lower='-0.5' upper='1.5'/></joint>
    </robot>)";
  auto h = build(xml, "", 300);
  CHECK(h->num_dofs() == 2 && h->dof_names[0] == "spin");
  CHECK(std::isinf(h->dof_lower[0]) && std::isinf(h->dof_upper[0]));
  CHECK(h->dof_mid(0) == 0.0 && std::isfinite(h->dof_mid(0)));
  CHECK(h->dof_mid(1) == 0.5);
  // One-sided and infinite limits on a prismatic joint: also 0.
  HandModel m;
  m.dof_lower = {-INFINITY, 0.0, -1.0};
  m.dof_upper = {1.0, INFINITY, 3.0};
  CHECK(m.dof_mid(0) == 0.0 && m.dof_mid(1) == 0.0 && m.dof_mid(2) == 1.0);
  for (const Pose& p : rest_link_poses(*h)) CHECK(p.p.allFinite() && p.R.allFinite());
  CHECK(h->num_points() == 300);
  for (int i = 0; i < h->num_points(); ++i) CHECK(h->point_local[size_t(i)].allFinite());
  for (int l = 0; l < h->num_links(); ++l) CHECK(std::isfinite(h->point_sphere_radius[size_t(l)]));
  // tip is no neighbour of palm (wheel lies between): a pair unless touching at rest.
  bool tip_palm = false;
  for (const auto& pr : h->collision_pairs) tip_palm |= pr.first == 2 && pr.second == 0;
  CHECK(tip_palm);
}

// With collision geometry chosen, a link that has only <visual> elements uses them (the SO-100
// jaw); a link with both keeps its collision ones; visual geometry uses visual everywhere.
TEST(visual_geometry_where_a_link_has_no_collision) {
  const char* xml = R"(<robot name='v'>
    <link name='both'><visual><geometry><sphere radius='0.05'/></geometry></visual>
      <collision><geometry><box size='0.02 0.03 0.04'/></geometry></collision></link>
    <link name='visual_only'><visual><origin xyz='0 0 0.01'/><geometry><cylinder radius='0.01' length='0.06'/></geometry></visual>
      <visual><geometry><box size='0.01 0.01 0.01'/></geometry></visual></link>
    <link name='bare'/>
    <joint name='j' type='revolute'><parent link='both'/><child link='visual_only'/><origin xyz='0 0 0.1'/>
      <axis xyz='1 0 0'/><limit lower='-1' upper='1'/></joint>
    <joint name='k' type='fixed'><parent link='both'/><child link='bare'/></joint>
    </robot>)";
  auto types = [](const HandModel& h, int l) {
    std::vector<int> t;
    for (const auto& s : h.link_shapes[size_t(l)]) t.push_back(int(s.geometry.type));
    return t;
  };
  for (bool visual : {false, true}) {
    auto h = build(xml, "", 200, 0, "", visual);
    CHECK(h->link_names[0] == "both" && h->link_names[1] == "visual_only" && h->link_names[2] == "bare");
    CHECK(types(*h, 0) == std::vector<int>{visual ? int(UrdfGeometry::Sphere) : int(UrdfGeometry::Box)});
    CHECK((types(*h, 1) == std::vector<int>{int(UrdfGeometry::Cylinder), int(UrdfGeometry::Box)}));
    CHECK(h->link_shapes[2].empty() && h->link_mesh[2].faces.empty() && !h->link_sdf[2]);
    CHECK(h->link_sdf[1] != nullptr && !h->link_mesh[1].faces.empty());
    int on_visual_only = 0;
    for (int i = 0; i < h->num_points(); ++i) on_visual_only += h->point_link[size_t(i)] == 1;
    CHECK_MSG(on_visual_only > 0, "points on the visual-only link");
  }
}

TEST_MAIN("hand_build")
