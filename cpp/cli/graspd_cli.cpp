// graspd_cli: command-line front end over the C ABI only (what a C++ user links).
#include <graspd/graspd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include <unistd.h>

int cmd_synth(int argc, char** argv);  // cmd_synth.cpp

bool parse_double_arg(const char* s, double* out) {
  char* end = nullptr;
  *out = std::strtod(s, &end);
  return end && *end == 0 && end != s && std::isfinite(*out);
}

bool parse_int_arg(const char* s, long long* out) {
  char* end = nullptr;
  *out = std::strtoll(s, &end, 10);
  return end && *end == 0 && end != s;
}

namespace {

const char* kUsage =
    "graspd_cli - differentiable contact-rich grasp synthesis (Grasp'D)\n"
    "\n"
    "usage: graspd_cli <command> [options]\n"
    "\n"
    "commands:\n"
    "  hand URDF [--base-link L] [--geometry collision|visual] [--points N] [--seed S]\n"
    "            [--package-dir DIR]...\n"
    "      print the hand's links, joints, limits and contact-point counts\n"
    "  sdf build MESH -o OUT [--scale S] [--resolution R] [--padding P]\n"
    "      build the object's signed distance grid from a mesh file and save it\n"
    "  sdf info GRID\n"
    "      print a saved grid's size, spacing, bounds and value range\n"
    "  sdf query GRID X Y Z [--r R]\n"
    "      signed distance [m] and gradient at a point of the object frame\n"
    "  synth --hand URDF --object MESH --out FILE [--num N] [--steps K] [--seed S] ...\n"
    "      synthesise grasps (Grasp'D) and write a grasp file; 'synth --help' lists every option\n"
    "  fuse CAMERAS.json -o GRID [--mesh OUT.obj] [--resolution R]\n"
    "      fuse depth images (16-bit PNG or NPY) into an object grid and a watertight mesh;\n"
    "      runs 'python3 -m graspd fuse' (needs the Python package)\n"
    "  eval FILE... [--top-k K] [-o DIR] [-j N]\n"
    "      evaluate grasp files (CA, IV, epsilon, Vol, SD in PyBullet, hold test) and write\n"
    "      the results table; runs 'python3 -m graspd eval' (needs the Python package)\n"
    "\n"
    "options:\n"
    "  -h, --help     this help\n"
    "  --version      library version\n"
    "\n"
    "Lengths are metres, angles radians, all in the object mesh's own frame.\n";

int die(const char* what) {
  std::fprintf(stderr, "graspd_cli: %s: %s\n", what, graspd_last_error());
  return 1;
}

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "graspd_cli: %s\n(run 'graspd_cli --help' for usage)\n", msg.c_str());
  return 2;
}

bool parse_double(const char* s, double* out) {
  char* end = nullptr;
  *out = std::strtod(s, &end);
  return end && *end == 0 && end != s;
}

bool parse_int(const char* s, long long* out) {
  char* end = nullptr;
  *out = std::strtoll(s, &end, 10);
  return end && *end == 0 && end != s;
}

const char* joint_type_name(int t) {
  switch (t) {
    case GRASPD_JOINT_FIXED: return "fixed";
    case GRASPD_JOINT_REVOLUTE: return "revolute";
    case GRASPD_JOINT_CONTINUOUS: return "continuous";
    case GRASPD_JOINT_PRISMATIC: return "prismatic";
  }
  return "?";
}

int cmd_hand(int argc, char** argv) {
  if (argc < 1) return usage_error("hand: missing URDF path");
  std::string urdf = argv[0], base_link, package_dirs;
  graspd_hand_options opts;
  graspd_hand_options_default(&opts);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) return nullptr;
      (void)name;
      return argv[++i];
    };
    long long n;
    if (a == "--base-link") {
      const char* v = value("--base-link");
      if (!v) return usage_error("--base-link needs a link name");
      base_link = v;
    } else if (a == "--geometry") {
      const char* v = value("--geometry");
      if (!v) return usage_error("--geometry needs collision or visual");
      if (std::string(v) == "collision") opts.geometry = GRASPD_GEOMETRY_COLLISION;
      else if (std::string(v) == "visual") opts.geometry = GRASPD_GEOMETRY_VISUAL;
      else return usage_error("--geometry must be collision or visual");
    } else if (a == "--points") {
      const char* v = value("--points");
      if (!v || !parse_int(v, &n) || n < 0) return usage_error("--points needs a count >= 0");
      opts.n_points = n;
    } else if (a == "--seed") {
      const char* v = value("--seed");
      if (!v || !parse_int(v, &n) || n < 0) return usage_error("--seed needs an integer >= 0");
      opts.seed = uint64_t(n);
    } else if (a == "--package-dir") {
      const char* v = value("--package-dir");
      if (!v) return usage_error("--package-dir needs a directory");
      if (!package_dirs.empty()) package_dirs += ":";
      package_dirs += v;
    } else {
      return usage_error("hand: unknown option '" + a + "'");
    }
  }
  opts.base_link = base_link.empty() ? nullptr : base_link.c_str();
  opts.package_dirs = package_dirs.empty() ? nullptr : package_dirs.c_str();
  graspd_hand* hand = nullptr;
  const auto t0 = std::chrono::steady_clock::now();
  if (graspd_hand_create_from_urdf(urdf.c_str(), &opts, &hand) != GRASPD_OK) return die("cannot load hand");
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int64_t nl, nd, nj, np, npairs;
  graspd_hand_get_sizes(hand, &nl, &nd, &nj, &np);
  graspd_hand_collision_pairs(hand, &npairs, nullptr, 0);
  std::vector<int32_t> links(np);
  graspd_hand_contact_points(hand, nullptr, 0, nullptr, 0, links.data(), np);
  std::vector<int64_t> count(nl, 0);
  for (int32_t l : links) ++count[l];
  std::printf("hand '%s': %lld links, %lld dofs, %lld contact points, %lld self-collision pairs (loaded in %.2f s)\n",
              graspd_hand_name(hand), (long long)nl, (long long)nd, (long long)np, (long long)npairs, secs);
  std::printf("\nlinks (parent; contact points):\n");
  for (int64_t l = 0; l < nl; ++l) {
    int64_t parent;
    graspd_hand_link_parent(hand, l, &parent);
    std::printf("  %3lld %-28s parent %-28s points %lld\n", (long long)l, graspd_hand_link_name(hand, l),
                parent < 0 ? "-" : graspd_hand_link_name(hand, parent), (long long)count[l]);
  }
  std::printf("\njoints (type; dof; limits):\n");
  for (int64_t j = 0; j < nj; ++j) {
    graspd_joint_info info;
    graspd_hand_joint_info(hand, j, &info);
    std::printf("  %-28s %-10s ", info.name, joint_type_name(info.type));
    if (info.dof < 0) std::printf("-\n");
    else if (info.is_mimic)
      std::printf("mimics %s (x %.4g %+.4g)\n", graspd_hand_dof_name(hand, info.dof), info.multiplier, info.offset);
    else std::printf("dof %-3lld [%.4f, %.4f]\n", (long long)info.dof, info.lower, info.upper);
  }
  graspd_hand_destroy(hand);
  return 0;
}

void print_info(const graspd_sdf_info& s) {
  std::printf("grid %lld x %lld x %lld nodes, spacing %.6g m\n", (long long)s.dims[0], (long long)s.dims[1],
              (long long)s.dims[2], s.spacing);
  std::printf("origin      (%.6g, %.6g, %.6g) m\n", s.origin[0], s.origin[1], s.origin[2]);
  std::printf("mesh bounds (%.6g, %.6g, %.6g) .. (%.6g, %.6g, %.6g) m\n", s.bbox_min[0], s.bbox_min[1], s.bbox_min[2],
              s.bbox_max[0], s.bbox_max[1], s.bbox_max[2]);
  std::printf("values      [%.6g, %.6g] m\n", s.min_value, s.max_value);
  if (s.num_faces) std::printf("source mesh %lld vertices, %lld faces\n", (long long)s.num_vertices, (long long)s.num_faces);
  std::printf("open-surface rays %.3f%%%s\n", 100 * s.unreliable_line_fraction,
              s.unreliable_line_fraction > 0 ? " (mesh has holes; signs from the remaining rays)" : "");
}

int cmd_sdf(int argc, char** argv) {
  if (argc < 1) return usage_error("sdf: missing subcommand (build, info, query)");
  const std::string sub = argv[0];
  if (sub == "build") {
    if (argc < 2) return usage_error("sdf build: missing mesh path");
    std::string mesh = argv[1], out;
    double scale = 1.0, padding = 0.01;
    long long res = 256;
    for (int i = 2; i < argc; ++i) {
      const std::string a = argv[i];
      if (i + 1 >= argc) return usage_error("sdf build: option '" + a + "' needs a value");
      const char* v = argv[++i];
      if (a == "-o" || a == "--output") out = v;
      else if (a == "--scale") { if (!parse_double(v, &scale)) return usage_error("--scale needs a number"); }
      else if (a == "--padding") { if (!parse_double(v, &padding)) return usage_error("--padding needs a number"); }
      else if (a == "--resolution") { if (!parse_int(v, &res)) return usage_error("--resolution needs an integer"); }
      else return usage_error("sdf build: unknown option '" + a + "'");
    }
    if (out.empty()) return usage_error("sdf build: give the output file with -o");
    graspd_sdf* sdf = nullptr;
    const auto t0 = std::chrono::steady_clock::now();
    if (graspd_sdf_create_from_file(mesh.c_str(), scale, res, padding, &sdf) != GRASPD_OK) return die("cannot build grid");
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (graspd_sdf_save(sdf, out.c_str()) != GRASPD_OK) {
      graspd_sdf_destroy(sdf);
      return die("cannot save grid");
    }
    graspd_sdf_info info;
    graspd_sdf_get_info(sdf, &info);
    std::printf("built in %.2f s with %d threads, saved to %s\n", secs, graspd_get_num_threads(), out.c_str());
    print_info(info);
    graspd_sdf_destroy(sdf);
    return 0;
  }
  if (sub == "info" || sub == "query") {
    if (argc < 2) return usage_error("sdf " + sub + ": missing grid path");
    graspd_sdf* sdf = nullptr;
    if (graspd_sdf_load(argv[1], &sdf) != GRASPD_OK) return die("cannot load grid");
    int rc = 0;
    if (sub == "info") {
      graspd_sdf_info info;
      graspd_sdf_get_info(sdf, &info);
      print_info(info);
    } else {
      double p[3], r = 0;
      if (argc < 5 || !parse_double(argv[2], &p[0]) || !parse_double(argv[3], &p[1]) || !parse_double(argv[4], &p[2])) {
        graspd_sdf_destroy(sdf);
        return usage_error("sdf query: needs X Y Z numbers");
      }
      if (argc == 7 && std::string(argv[5]) == "--r") {
        if (!parse_double(argv[6], &r)) { graspd_sdf_destroy(sdf); return usage_error("--r needs a number"); }
      } else if (argc != 5) {
        graspd_sdf_destroy(sdf);
        return usage_error("sdf query: unexpected arguments");
      }
      double phi, grad[3];
      if (graspd_sdf_query(sdf, p, 1, r, &phi, grad) != GRASPD_OK) rc = die("query failed");
      else std::printf("phi %.9g m  grad (%.6f, %.6f, %.6f)\n", phi, grad[0], grad[1], grad[2]);
    }
    graspd_sdf_destroy(sdf);
    return rc;
  }
  return usage_error("sdf: unknown subcommand '" + sub + "'");
}

}  // namespace

int main(int argc, char** argv) {
  if (graspd_version() != GRASPD_VERSION_NUMBER) {
    std::fprintf(stderr, "graspd_cli: library version %s does not match the header's\n", graspd_version_string());
    return 1;
  }
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help" || cmd == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (cmd == "--version") {
    std::printf("graspd %s\n", graspd_version_string());
    return 0;
  }
  if (cmd == "hand") return cmd_hand(argc - 2, argv + 2);
  if (cmd == "sdf") return cmd_sdf(argc - 2, argv + 2);
  if (cmd == "synth") return cmd_synth(argc - 2, argv + 2);
  if (cmd == "eval" || cmd == "fuse") {
    // Evaluation needs PyBullet and SciPy, fusion reads image files: hand over to Python.
    const char* py = std::getenv("GRASPD_PYTHON");
    if (!py || !*py) py = "python3";
    std::vector<char*> args = {const_cast<char*>(py), const_cast<char*>("-m"), const_cast<char*>("graspd")};
    for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
    args.push_back(nullptr);
    execvp(py, args.data());
    std::fprintf(stderr, "graspd_cli: %s runs '%s -m graspd %s', which could not start: %s\n"
                 "(install the Python package with 'pip install .', or set GRASPD_PYTHON)\n", cmd.c_str(), py,
                 cmd.c_str(), std::strerror(errno));
    return 1;
  }
  return usage_error("unknown command '" + cmd + "'");
}
