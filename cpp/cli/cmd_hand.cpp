// graspd_cli hand: the links, joints, limits and contact points of a URDF hand, and the hand
// model synthesis infers from them.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"

namespace graspd_cli {

namespace {
const char* joint_type_name(int t) {
  switch (t) {
    case GRASPD_JOINT_FIXED: return "fixed";
    case GRASPD_JOINT_REVOLUTE: return "revolute";
    case GRASPD_JOINT_CONTINUOUS: return "continuous";
    case GRASPD_JOINT_PRISMATIC: return "prismatic";
  }
  return "?";
}
const char* role_name(int32_t r) {
  switch (r) {
    case GRASPD_DOF_CLOSE: return "close";
    case GRASPD_DOF_SPREAD: return "spread";
    case GRASPD_DOF_OPPOSE: return "oppose";
    case GRASPD_DOF_INACTIVE: return "inactive";
  }
  return "?";
}

// The hand model synthesis infers (graspd.InferredHand): palm frame, size, each dof's role,
// closing direction, open and closed value.
int print_inferred(const graspd_hand* hand, int64_t nd) {
  graspd_hand_frame f;
  const size_t n = size_t(std::max<int64_t>(nd, 1));
  std::vector<double> open_q(n), closed_q(n);
  std::vector<int32_t> sign(n), role(n);
  double size = 0;
  int32_t gripper = 0;
  if (graspd_hand_frame_default(hand, &f, open_q.data(), int64_t(n)) != GRASPD_OK ||
      graspd_hand_inferred(hand, sign.data(), int64_t(n), role.data(), int64_t(n), closed_q.data(), int64_t(n), &size,
                           &gripper) != GRASPD_OK)
    return fail("hand", "cannot infer the hand model");
  const bool closes = std::find(role.begin(), role.begin() + nd, GRASPD_DOF_CLOSE) != role.begin() + nd;
  std::printf("\ninferred hand model (docs/method.md#hand-model): %s\n",
              !closes   ? "rigid (no joint closes it)"
              : gripper ? "a gripper (its jaws close toward each other; it approaches along them)"
                        : "a hand (its fingers close over the palm)");
  std::printf("  palm link    %s\n", graspd_hand_link_name(hand, f.palm_link));
  std::printf("  centre [m]   %+.4f %+.4f %+.4f   (palm-link frame)\n", f.center[0], f.center[1], f.center[2]);
  std::printf("  normal       %+.4f %+.4f %+.4f\n", f.normal[0], f.normal[1], f.normal[2]);
  std::printf("  finger       %+.4f %+.4f %+.4f\n", f.finger[0], f.finger[1], f.finger[2]);
  std::printf("  size [m]     %.4f\n", size);
  if (nd > 0) std::printf("  %-28s %-8s %-7s %-10s %s\n", "dof", "role", "closes", "open", "closed");
  for (int64_t j = 0; j < nd; ++j)
    std::printf("  %-28s %-8s %-7s %+-10.4f %+.4f\n", graspd_hand_dof_name(hand, j), role_name(role[size_t(j)]),
                role[size_t(j)] != GRASPD_DOF_CLOSE ? "-" : sign[size_t(j)] > 0 ? "up" : sign[size_t(j)] < 0 ? "down" : "-",
                open_q[size_t(j)], closed_q[size_t(j)]);
  warn_cannot_close("hand", role.data(), nd);
  return 0;
}
}  // namespace

int cmd_hand(int argc, char** argv) {
  if (argc < 1) return usage_error(nullptr, "hand: missing URDF path");
  const std::string urdf = argv[0];
  std::string base_link, package_dirs;
  graspd_hand_options opts;
  graspd_hand_options_default(&opts);
  ArgCursor args(argc - 1, argv + 1);
  while (!args.done()) {
    const std::string a = args.next();
    long long n;
    if (a == "--base-link") {
      const char* v = args.value();
      if (!v) return usage_error(nullptr, "--base-link needs a link name");
      base_link = v;
    } else if (a == "--geometry") {
      const char* v = args.value();
      if (!v) return usage_error(nullptr, "--geometry needs collision or visual");
      if (std::string(v) == "collision") opts.geometry = GRASPD_GEOMETRY_COLLISION;
      else if (std::string(v) == "visual") opts.geometry = GRASPD_GEOMETRY_VISUAL;
      else return usage_error(nullptr, "--geometry must be collision or visual");
    } else if (a == "--points") {
      if (!parse_int(args.value(), &n, 0)) return usage_error(nullptr, "--points needs a count >= 0");
      opts.n_points = n;
    } else if (a == "--seed") {
      if (!parse_int(args.value(), &n, 0)) return usage_error(nullptr, "--seed needs an integer >= 0");
      opts.seed = uint64_t(n);
    } else if (a == "--package-dir") {
      const char* v = args.value();
      if (!v) return usage_error(nullptr, "--package-dir needs a directory");
      if (!package_dirs.empty()) package_dirs += ":";
      package_dirs += v;
    } else {
      return usage_error(nullptr, "hand: unknown option '" + a + "'");
    }
  }
  opts.base_link = base_link.empty() ? nullptr : base_link.c_str();
  opts.package_dirs = package_dirs.empty() ? nullptr : package_dirs.c_str();
  graspd_hand* raw = nullptr;
  const auto t0 = std::chrono::steady_clock::now();
  if (graspd_hand_create_from_urdf(urdf.c_str(), &opts, &raw) != GRASPD_OK) return fail(nullptr, "cannot load hand");
  const HandPtr hand(raw);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int64_t nl, nd, nj, np, npairs;
  graspd_hand_get_sizes(hand.get(), &nl, &nd, &nj, &np);
  graspd_hand_collision_pairs(hand.get(), &npairs, nullptr, 0);
  std::vector<int32_t> links(np);
  graspd_hand_contact_points(hand.get(), nullptr, 0, nullptr, 0, links.data(), np);
  std::vector<int64_t> count(nl, 0);
  for (int32_t l : links) ++count[l];
  std::printf("hand '%s': %lld links, %lld dofs, %lld contact points, %lld self-collision pairs (loaded in %.2f s)\n",
              graspd_hand_name(hand.get()), (long long)nl, (long long)nd, (long long)np, (long long)npairs, secs);
  std::printf("\nlinks (parent; contact points):\n");
  for (int64_t l = 0; l < nl; ++l) {
    int64_t parent;
    graspd_hand_link_parent(hand.get(), l, &parent);
    std::printf("  %3lld %-28s parent %-28s points %lld\n", (long long)l, graspd_hand_link_name(hand.get(), l),
                parent < 0 ? "-" : graspd_hand_link_name(hand.get(), parent), (long long)count[l]);
  }
  std::printf("\njoints (type; dof; limits):\n");
  for (int64_t j = 0; j < nj; ++j) {
    graspd_joint_info info;
    graspd_hand_joint_info(hand.get(), j, &info);
    std::printf("  %-28s %-10s ", info.name, joint_type_name(info.type));
    if (info.dof < 0) std::printf("-\n");
    else if (info.is_mimic)
      std::printf("mimics %s (x %.4g %+.4g)\n", graspd_hand_dof_name(hand.get(), info.dof), info.multiplier,
                  info.offset);
    else std::printf("dof %-3lld [%.4f, %.4f]\n", (long long)info.dof, info.lower, info.upper);
  }
  return print_inferred(hand.get(), nd);
}

}  // namespace graspd_cli
