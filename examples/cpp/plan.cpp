// Minimal C++ planner skeleton linking the installed graspd package:
//   plan HAND.urdf PACKAGE_DIRS
#include <graspd/graspd.h>

#include <cstdio>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: plan HAND.urdf [PACKAGE_DIRS]\n");
    return 2;
  }
  graspd_hand_options opts;
  graspd_hand_options_default(&opts);
  opts.package_dirs = argc > 2 ? argv[2] : nullptr;  // folder holding the URDF's packages
  graspd_hand* hand = nullptr;
  if (graspd_hand_create_from_urdf(argv[1], &opts, &hand) != GRASPD_OK) {
    std::fprintf(stderr, "%s\n", graspd_last_error());
    return 1;
  }
  int64_t nl, nd, nj, np;
  graspd_hand_get_sizes(hand, &nl, &nd, &nj, &np);
  std::vector<double> base = {0, 0, 0, 0, 0, 0, 1}, q(nd), poses(nl * 16);
  graspd_hand_neutral(hand, q.data(), nd);  // the middle of each joint's range
  // Outputs sized by the hand carry their capacity in elements; a short one is refused, unwritten.
  if (graspd_hand_link_poses(hand, 1, base.data(), q.data(), poses.data(), int64_t(poses.size())) != GRASPD_OK) {
    std::fprintf(stderr, "%s\n", graspd_last_error());
    return 1;
  }
  std::printf("%lld links, %lld dofs, %lld contact points\n", (long long)nl, (long long)nd, (long long)np);
  std::printf("last link at (%.4f, %.4f, %.4f) m\n", poses[(nl - 1) * 16 + 3], poses[(nl - 1) * 16 + 7],
              poses[(nl - 1) * 16 + 11]);
  graspd_hand_destroy(hand);
  return 0;
}
