// graspd_cli synth: grasp synthesis from the command line, over the C ABI only.
#include <graspd/graspd.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

bool parse_double_arg(const char* s, double* out);  // graspd_cli.cpp
bool parse_int_arg(const char* s, long long* out);

namespace {

const char* kSynthUsage =
    "usage: graspd_cli synth --hand HAND.urdf --object MESH --out grasps.json [options]\n"
    "\n"
    "Synthesise grasps with Grasp'D (docs/method.md) and write them in the grasp file format\n"
    "(docs/grasp_format.md), in the object mesh's frame and units times --scale.\n"
    "\n"
    "  --hand URDF            hand URDF (required)\n"
    "  --base-link L          root link of the hand subtree (default: the URDF root)\n"
    "  --hand-spec S          hand-spec XML: palm frame and open pose (default: derived)\n"
    "  --package-dir DIR      where package:// URIs resolve (repeatable)\n"
    "  --points N             hand contact points (3000)\n"
    "  --object MESH          object mesh file: OBJ, STL, PLY, ... (required)\n"
    "  --scale s              mesh vertices times s (1)\n"
    "  --resolution R         SDF grid cells along the longest axis (256)\n"
    "  --mass M               object mass [kg] the simulations assume (2)\n"
    "  --num N                grasps (10)\n"
    "  --steps K              optimiser steps per grasp (7000)\n"
    "  --seed S               grasp k starts from seed S + k (0)\n"
    "  --threads T            OpenMP threads (default: all cores)\n"
    "  --disturbances D       axes | paper | diagonals: initial object velocities (axes)\n"
    "  --no-relaxation        optimise L_grasp directly (ablation)\n"
    "  --coarse-to-fine       the paper's coarse-to-fine schedule (off by default)\n"
    "  --no-coarse-to-fine    r = 0 throughout (the default)\n"
    "  --no-leaky             alpha = 0 (ablation)\n"
    "  --alpha A              leaky-gradient factor (0.1)\n"
    "  --lr-pose X            Adamax learning rate of pose and joints (0.003)\n"
    "  --lr-force X           Adamax learning rate of the prescribed forces [N] (0.01)\n"
    "  --history-every K      record the loss terms and the hand every K steps (0: off)\n"
    "  --out FILE             output grasp file (required)\n"
    "  --quiet                no progress display\n";

const double kV = 0.01 * 1.7320508075688772;

std::vector<double> disturbances(const std::string& name) {
  std::vector<double> v(6, 0.0);
  if (name == "paper") {
    for (double s : {1.0, -1.0}) v.insert(v.end(), {0.01 * s, 0.01 * s, 0.01 * s, 0, 0, 0});
  } else if (name == "axes") {
    for (int a = 0; a < 3; ++a)
      for (double s : {1.0, -1.0}) {
        double u[6] = {0, 0, 0, 0, 0, 0};
        u[a] = s * kV;
        v.insert(v.end(), u, u + 6);
      }
  } else if (name == "diagonals") {
    for (double x : {1.0, -1.0})
      for (double y : {1.0, -1.0})
        for (double z : {1.0, -1.0}) v.insert(v.end(), {0.01 * x, 0.01 * y, 0.01 * z, 0, 0, 0});
  } else {
    v.clear();
  }
  return v;
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else o += c;
  }
  return o + "\"";
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

int fail(const char* what) {
  std::fprintf(stderr, "graspd_cli synth: %s: %s\n", what, graspd_last_error());
  return 1;
}

int bad(const std::string& msg) {
  std::fprintf(stderr, "graspd_cli synth: %s\n(run 'graspd_cli synth --help' for usage)\n", msg.c_str());
  return 2;
}

struct Progress {
  bool on;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
};

int progress_cb(int64_t done, int64_t total, void* user) {
  Progress& p = *static_cast<Progress*>(user);
  if (!p.on) return 0;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - p.t0).count();
  const double eta = done ? el * double(total - done) / double(done) : 0.0;
  std::fprintf(stderr, "\rsynthesising: %5.1f%%  %6.1f s elapsed, ~%5.1f s left ", 100.0 * double(done) / double(total),
               el, eta);
  if (done >= total) std::fputc('\n', stderr);
  std::fflush(stderr);
  return 0;
}

}  // namespace

int cmd_synth(int argc, char** argv) {
  std::string urdf, base_link, spec, package_dirs, mesh, out, dist = "axes";
  double scale = 1, mass = 2.0, alpha = 0.1;
  long long num = 10, steps = 7000, seed = 0, threads = 0, resolution = 256, points = 3000, hist = 0;
  bool relaxed = true, c2f = false, quiet = false;
  graspd_synth_options so;
  graspd_synth_options_default(&so);
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::fputs(kSynthUsage, stdout);
      return 0;
    }
    auto str = [&](std::string& dst) {
      if (i + 1 >= argc) return false;
      dst = argv[++i];
      return true;
    };
    auto dbl = [&](double& dst) { return i + 1 < argc && parse_double_arg(argv[++i], &dst); };
    auto integer = [&](long long& dst, long long lo) {
      return i + 1 < argc && parse_int_arg(argv[++i], &dst) && dst >= lo;
    };
    bool ok = true;
    if (a == "--hand") ok = str(urdf);
    else if (a == "--base-link") ok = str(base_link);
    else if (a == "--hand-spec") ok = str(spec);
    else if (a == "--package-dir") {
      std::string d;
      ok = str(d);
      package_dirs += (package_dirs.empty() ? "" : ":") + d;
    } else if (a == "--points") ok = integer(points, 1);
    else if (a == "--object") ok = str(mesh);
    else if (a == "--scale") ok = dbl(scale) && scale > 0;
    else if (a == "--resolution") ok = integer(resolution, 8);
    else if (a == "--mass") ok = dbl(mass) && mass > 0;
    else if (a == "--num") ok = integer(num, 1);
    else if (a == "--steps") ok = integer(steps, 0);
    else if (a == "--seed") ok = integer(seed, 0);
    else if (a == "--threads") ok = integer(threads, 0);
    else if (a == "--disturbances") ok = str(dist) && !disturbances(dist).empty();
    else if (a == "--no-relaxation") relaxed = false;
    else if (a == "--no-coarse-to-fine") c2f = false;
    else if (a == "--coarse-to-fine") c2f = true;
    else if (a == "--no-leaky") alpha = 0;
    else if (a == "--alpha") ok = dbl(alpha) && alpha >= 0 && alpha <= 1;
    else if (a == "--lr-pose") ok = dbl(so.lr_pose) && so.lr_pose >= 0;
    else if (a == "--lr-force") ok = dbl(so.lr_force) && so.lr_force >= 0;
    else if (a == "--history-every") ok = integer(hist, 0);
    else if (a == "--out" || a == "-o") ok = str(out);
    else if (a == "--quiet") quiet = true;
    else return bad("unknown option '" + a + "'");
    if (!ok) return bad("bad or missing value for " + a);
  }
  if (urdf.empty()) return bad("--hand is required");
  if (mesh.empty()) return bad("--object is required");
  if (out.empty()) return bad("--out is required");

  graspd_hand_options ho;
  graspd_hand_options_default(&ho);
  ho.base_link = base_link.empty() ? nullptr : base_link.c_str();
  ho.package_dirs = package_dirs.empty() ? nullptr : package_dirs.c_str();
  ho.n_points = points;
  graspd_hand* hand = nullptr;
  if (graspd_hand_create_from_urdf(urdf.c_str(), &ho, &hand) != GRASPD_OK) return fail("cannot load the hand");
  int64_t nl, nd, nj, np;
  graspd_hand_get_sizes(hand, &nl, &nd, &nj, &np);
  graspd_hand_frame frame;
  std::vector<double> open_q(nd);
  const graspd_status fs = spec.empty() ? graspd_hand_frame_default(hand, &frame, open_q.data(), nd)
                                        : graspd_hand_frame_from_spec(hand, spec.c_str(), &frame, open_q.data(), nd);
  if (fs != GRASPD_OK) {
    graspd_hand_destroy(hand);
    return fail("cannot read the hand-spec");
  }
  graspd_sdf* sdf = nullptr;
  if (graspd_sdf_create_from_file(mesh.c_str(), scale, resolution, 0.01, &sdf) != GRASPD_OK) {
    graspd_hand_destroy(hand);
    return fail("cannot build the object");
  }
  // Object dynamics: mass properties of a closed mesh, else a solid box of its bounds.
  graspd_energy_setup setup{};
  graspd_contact_params_default(&setup.contact);
  setup.contact.alpha = alpha;
  graspd_sim_params_default(&setup.sim);
  if (graspd_sim_params_of_object(sdf, mass, &setup.sim, nullptr) != GRASPD_OK) {
    graspd_sdf_destroy(sdf);
    graspd_hand_destroy(hand);
    return fail("object dynamics");
  }
  const std::vector<double> init = disturbances(dist);
  setup.num_sims = int64_t(init.size() / 6);
  setup.initial = init.data();
  setup.relaxed = relaxed ? 1 : 0;
  so.steps = steps;
  so.coarse_to_fine = c2f ? 1 : 0;
  so.history_every = hist;
  if (threads > 0) graspd_set_num_threads(int(threads));

  int64_t n;
  graspd_energy_num_params(hand, &setup, &n);
  std::vector<uint64_t> seeds(num);
  for (long long k = 0; k < num; ++k) seeds[k] = uint64_t(seed + k);
  std::vector<double> params(num * n), terms(num * GRASPD_NUM_TERMS), r0(num);
  const int64_t H = hist > 0 ? steps / hist : 0;
  const int64_t row = 1 + GRASPD_NUM_TERMS + 7 + nd;
  std::vector<double> history(size_t(num * H * row));
  Progress prog{!quiet && isatty(2)};
  if (!quiet && !prog.on)
    std::fprintf(stderr, "synthesising %lld grasps x %lld steps (%lld contact points, %s disturbances)\n", num, steps,
                 (long long)np, dist.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  const graspd_status st = graspd_synthesize(hand, sdf, &frame, open_q.data(), &setup, &so, num, seeds.data(),
                                             params.data(), terms.data(), r0.data(), H ? history.data() : nullptr,
                                             progress_cb, &prog);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (st != GRASPD_OK) {
    graspd_sdf_destroy(sdf);
    graspd_hand_destroy(hand);
    return fail("synthesis failed");
  }
  FILE* f = std::fopen(out.c_str(), "w");
  if (!f) {
    std::fprintf(stderr, "graspd_cli synth: cannot write '%s': %s\n", out.c_str(), std::strerror(errno));
    graspd_sdf_destroy(sdf);
    graspd_hand_destroy(hand);
    return 1;
  }
  const char* names[GRASPD_NUM_TERMS] = {"task", "phys", "range", "limit", "inter", "grasp"};
  char cwd[4096];
  auto absolute = [&](const std::string& p) {
    if (!p.empty() && p[0] == '/') return p;
    return std::string(getcwd(cwd, sizeof cwd) ? cwd : ".") + "/" + p;
  };
  std::fprintf(f, "{\n  \"format\": \"graspd-grasps\",\n  \"version\": 1,\n");
  std::fprintf(f, "  \"hand\": {\"urdf\": %s", json_string(absolute(urdf)).c_str());
  if (!base_link.empty()) std::fprintf(f, ", \"base_link\": %s", json_string(base_link).c_str());
  std::fprintf(f, ", \"geometry\": \"collision\"},\n");
  std::fprintf(f, "  \"object\": {\"mesh\": %s, \"scale\": %s},\n", json_string(absolute(mesh)).c_str(), fmt(scale).c_str());
  std::fprintf(f, "  \"synthesis\": {\"steps\": %lld, \"relaxed\": %s, \"coarse_to_fine\": %s, \"alpha\": %s, "
               "\"disturbances\": %s, \"mass\": %s, \"contact_points\": %lld, \"wall_s\": %s},\n",
               steps, relaxed ? "true" : "false", c2f ? "true" : "false", fmt(alpha).c_str(), json_string(dist).c_str(),
               fmt(mass).c_str(), (long long)np, fmt(secs).c_str());
  std::fprintf(f, "  \"grasps\": [\n");
  for (long long k = 0; k < num; ++k) {
    const double* x = params.data() + n * k;
    std::fprintf(f, "    {\"id\": \"seed%llu\", \"seed\": %llu,\n", (unsigned long long)seeds[k],
                 (unsigned long long)seeds[k]);
    std::fprintf(f, "     \"base_position\": [%s, %s, %s],\n", fmt(x[0]).c_str(), fmt(x[1]).c_str(), fmt(x[2]).c_str());
    std::fprintf(f, "     \"base_quaternion_xyzw\": [%s, %s, %s, %s],\n", fmt(x[3]).c_str(), fmt(x[4]).c_str(),
                 fmt(x[5]).c_str(), fmt(x[6]).c_str());
    std::fprintf(f, "     \"joint_positions\": {");
    for (int64_t j = 0; j < nd; ++j)
      std::fprintf(f, "%s%s: %s", j ? ", " : "", json_string(graspd_hand_dof_name(hand, j)).c_str(),
                   fmt(x[7 + j]).c_str());
    std::fprintf(f, "},\n     \"losses\": {");
    for (int t = 0; t < GRASPD_NUM_TERMS; ++t)
      std::fprintf(f, "%s\"%s\": %s", t ? ", " : "", names[t], fmt(terms[GRASPD_NUM_TERMS * k + t]).c_str());
    std::fprintf(f, "},\n     \"synthesis\": {\"r0\": %s}", fmt(r0[k]).c_str());
    if (H) {
      std::fprintf(f, ",\n     \"history\": {\"every\": %lld, \"terms\": [\"step\"", hist);
      for (const char* nm : names) std::fprintf(f, ", \"%s\"", nm);
      std::fprintf(f, "], \"values\": [");
      for (int64_t r = 0; r < H; ++r) {
        const double* hr = history.data() + (k * H + r) * row;
        std::fprintf(f, "%s[", r ? ", " : "");
        for (int t = 0; t <= GRASPD_NUM_TERMS; ++t) std::fprintf(f, "%s%s", t ? ", " : "", fmt(hr[t]).c_str());
        std::fprintf(f, "]");
      }
      std::fprintf(f, "], \"base_pose\": [");
      for (int64_t r = 0; r < H; ++r) {
        const double* hr = history.data() + (k * H + r) * row + 1 + GRASPD_NUM_TERMS;
        std::fprintf(f, "%s[", r ? ", " : "");
        for (int t = 0; t < 7; ++t) std::fprintf(f, "%s%s", t ? ", " : "", fmt(hr[t]).c_str());
        std::fprintf(f, "]");
      }
      std::fprintf(f, "], \"joint_positions\": [");
      for (int64_t r = 0; r < H; ++r) {
        const double* hr = history.data() + (k * H + r) * row + 1 + GRASPD_NUM_TERMS + 7;
        std::fprintf(f, "%s[", r ? ", " : "");
        for (int64_t t = 0; t < nd; ++t) std::fprintf(f, "%s%s", t ? ", " : "", fmt(hr[t]).c_str());
        std::fprintf(f, "]");
      }
      std::fprintf(f, "]}");
    }
    std::fprintf(f, "}%s\n", k + 1 < num ? "," : "");
  }
  std::fprintf(f, "  ]\n}\n");
  const bool write_ok = std::fclose(f) == 0;
  std::fprintf(stderr, "wrote %lld grasps to %s (%.1f s, %.3f s per grasp)\n", num, out.c_str(), secs, secs / double(num));
  graspd_sdf_destroy(sdf);
  graspd_hand_destroy(hand);
  if (!write_ok) {
    std::fprintf(stderr, "graspd_cli synth: error writing '%s'\n", out.c_str());
    return 1;
  }
  return 0;
}
