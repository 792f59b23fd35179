// graspd_cli synth: the options and their help.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cli_common.hpp"
#include "synth.hpp"

namespace graspd_cli {

namespace {
std::string disturbance_names(const char* sep) {
  std::string s;
  for (int64_t i = 0; const char* name = graspd_disturbance_name(i); ++i) s += (i ? sep : "") + std::string(name);
  return s;
}

// "A,B": two non-empty link names (no ';' or newline, which the C ABI's list uses).
bool link_pair(const std::string& s) {
  const size_t c = s.find(',');
  return c != std::string::npos && c > 0 && c + 1 < s.size() && s.find(',', c + 1) == std::string::npos &&
         s.find_first_of(";\n") == std::string::npos;
}

bool known_disturbances(const std::string& name) {
  for (int64_t i = 0; const char* n = graspd_disturbance_name(i); ++i)
    if (name == n) return true;
  return false;
}

// A default value as the help prints it: the shortest form that reads back exactly (%.17g
// trimmed to %g where that is the same double).
std::string shortest(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  if (std::strtod(b, nullptr) != v) std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
}  // namespace

std::string synth_usage() {
  const SynthArgs d;  // the defaults: the library's (synth_options_default, contact_params_default)
  std::string u =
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
      "  --collision-pair A,B   also test links A and B for self-collision (repeatable)\n"
      "  --no-collision-pair A,B  never test links A and B for self-collision (repeatable)\n"
      "  --self-collision-margin M  [m] self-collision acts within this distance (" +
      shortest(d.self_collision_margin) + ")\n"
      "  --object MESH          object mesh file: OBJ, STL, PLY, ... (required)\n"
      "  --scale s              mesh vertices times s (1)\n"
      "  --resolution R         SDF grid cells along the longest axis (256)\n"
      "  --mass M               object mass [kg] the simulations assume (" + shortest(d.mass) + ")\n"
      "  --num N                grasps (10)\n"
      "  --steps K              optimiser steps per grasp (" + std::to_string(d.steps) + ")\n"
      "  --seed S               grasp k starts from seed S + k (0)\n"
      "  --threads T            OpenMP threads (default: all cores)\n";
  u += "  --disturbances D       " + disturbance_names(" | ") + ": initial object velocities (" + d.disturbances +
       ")\n";
  u +=
      "  --no-relaxation        optimise L_grasp directly (ablation)\n"
      "  --coarse-to-fine       the paper's coarse-to-fine schedule (off by default)\n"
      "  --no-coarse-to-fine    r = 0 throughout (the default)\n"
      "  --no-leaky             alpha = 0 (ablation)\n"
      "  --alpha A              leaky-gradient factor (" + shortest(d.alpha) + ")\n"
      "  --lr-pose X            Adamax learning rate of pose and joints (" + shortest(d.lr_pose) + ")\n"
      "  --lr-force X           Adamax learning rate of the prescribed forces [N] (" + shortest(d.lr_force) + ")\n"
      "  --c-task C             MDMM bound of the task constraint [m/s] (" + shortest(d.c_task) + ")\n"
      "  --candidates P         starts per returned grasp, the best after screening goes on (" +
      std::to_string(d.candidates) + ")\n"
      "  --candidate-fraction F share of the steps every candidate runs before the choice (" +
      shortest(d.candidate_fraction) + ")\n"
      "  --finalists K          screened candidates that run to the end, the lowest final task wins (" +
      std::to_string(d.finalists) + ")\n"
      "  --object-points N      object surface points kept out of the hand's links (" +
      std::to_string(d.object_points) + ": none; 2048 measured in docs/method.md)\n"
      "  --object-margin M      [m] depth inside a link an object point reaches for free (" +
      shortest(d.object_margin) + ")\n"
      "  --approach-distance D  [m] initial palm distance from the surface (0: from the hand's size)\n"
      "  --c-limit C            MDMM bound of the joint-limit constraint [rad] (" + shortest(d.c_limit) + ")\n"
      "  --pregrasp-open F      smallest share of a finger's way to its opening limits in the pre-grasp (" +
      shortest(d.approach.open_min) + ")\n"
      "  --squeeze F            share of that way the squeeze closes past the grasp (" +
      shortest(d.approach.squeeze) + ")\n"
      "  --squeeze-travel M     [m] the least travel of a finger's contact points in the squeeze (" +
      shortest(d.approach.squeeze_travel) + "; 0: off)\n"
      "  --history-every K      record the loss terms and the hand every K steps (0: off)\n"
      "  --out FILE             output grasp file (required)\n"
      "  --quiet                no progress display\n";
  return u;
}

int parse_synth_args(int argc, char** argv, SynthArgs* out, bool* help) {
  SynthArgs& s = *out;
  *help = false;
  ArgCursor args(argc, argv);
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "-h" || a == "--help") {
      *help = true;
      return 0;
    }
    auto str = [&](std::string& dst) {
      const char* v = args.value();
      if (v) dst = v;
      return v != nullptr;
    };
    auto dbl = [&](double& dst) { return parse_double(args.value(), &dst); };
    auto integer = [&](long long& dst, long long lo) { return parse_int(args.value(), &dst, lo); };
    bool ok = true;
    if (a == "--hand") ok = str(s.urdf);
    else if (a == "--base-link") ok = str(s.base_link);
    else if (a == "--hand-spec") ok = str(s.hand_spec);
    else if (a == "--package-dir") {
      std::string d;
      ok = str(d);
      s.package_dirs += (s.package_dirs.empty() ? "" : ":") + d;
    } else if (a == "--collision-pair" || a == "--no-collision-pair") {
      std::string pr;
      ok = str(pr) && link_pair(pr);
      if (!ok) return usage_error("synth", a + ": expected two link names as A,B, got '" + pr + "'");
      std::string& dst = a == "--collision-pair" ? s.extra_collision_pairs : s.remove_collision_pairs;
      dst += (dst.empty() ? "" : ";") + pr;
    } else if (a == "--self-collision-margin") ok = dbl(s.self_collision_margin) && s.self_collision_margin >= 0;
    else if (a == "--points") ok = integer(s.points, 1);
    else if (a == "--object") ok = str(s.mesh);
    else if (a == "--scale") ok = dbl(s.scale) && s.scale > 0;
    else if (a == "--resolution") ok = integer(s.resolution, 8);
    else if (a == "--mass") ok = dbl(s.mass) && s.mass > 0;
    else if (a == "--num") ok = integer(s.num, 1);
    else if (a == "--steps") ok = integer(s.steps, 0);
    else if (a == "--seed") ok = integer(s.seed, 0);
    else if (a == "--threads") ok = integer(s.threads, 0);
    else if (a == "--disturbances") {
      ok = str(s.disturbances);
      if (ok && !known_disturbances(s.disturbances))
        return usage_error("synth", "--disturbances: unknown set '" + s.disturbances + "' (known: " +
                                        disturbance_names(", ") + ")");
    } else if (a == "--no-relaxation") s.relaxed = false;
    else if (a == "--no-coarse-to-fine") s.coarse_to_fine = false;
    else if (a == "--coarse-to-fine") s.coarse_to_fine = true;
    else if (a == "--no-leaky") s.alpha = 0;
    else if (a == "--alpha") ok = dbl(s.alpha) && s.alpha >= 0 && s.alpha <= 1;
    else if (a == "--lr-pose") ok = dbl(s.lr_pose) && s.lr_pose >= 0;
    else if (a == "--lr-force") ok = dbl(s.lr_force) && s.lr_force >= 0;
    else if (a == "--c-task") ok = dbl(s.c_task) && s.c_task >= 0;
    else if (a == "--candidates") ok = integer(s.candidates, 1) && s.candidates <= 1000;
    else if (a == "--candidate-fraction") ok = dbl(s.candidate_fraction) && s.candidate_fraction >= 0 && s.candidate_fraction <= 1;
    else if (a == "--finalists") ok = integer(s.finalists, 1) && s.finalists <= 1000;
    else if (a == "--object-points") ok = integer(s.object_points, 0) && s.object_points <= 1000000;
    else if (a == "--object-margin") ok = dbl(s.object_margin) && s.object_margin >= 0;
    else if (a == "--approach-distance") ok = dbl(s.approach_distance) && s.approach_distance >= 0;
    else if (a == "--c-limit") ok = dbl(s.c_limit) && s.c_limit >= 0;
    else if (a == "--pregrasp-open") ok = dbl(s.approach.open_min) && s.approach.open_min >= 0 && s.approach.open_min <= 1;
    else if (a == "--squeeze") ok = dbl(s.approach.squeeze) && s.approach.squeeze >= 0;
    else if (a == "--squeeze-travel") ok = dbl(s.approach.squeeze_travel) && s.approach.squeeze_travel >= 0;
    else if (a == "--history-every") ok = integer(s.history_every, 0);
    else if (a == "--out" || a == "-o") ok = str(s.out);
    else if (a == "--quiet") s.quiet = true;
    else return usage_error("synth", "unknown option '" + a + "'");
    if (!ok) return usage_error("synth", "bad or missing value for " + a);
  }
  if (s.urdf.empty()) return usage_error("synth", "--hand is required");
  if (s.mesh.empty()) return usage_error("synth", "--object is required");
  if (s.out.empty()) return usage_error("synth", "--out is required");
  return 0;
}

}  // namespace graspd_cli
