#include "kinematics/hand_model.hpp"

#include <cmath>

#include "common/error.hpp"
#include "kinematics/contact_points.hpp"
#include "kinematics/hand_tree.hpp"
#include "kinematics/link_geometry.hpp"
#include "kinematics/self_collision.hpp"

namespace graspd {

std::unique_ptr<HandModel> build_hand(const UrdfModel& urdf, const std::string& urdf_dir,
                                      const HandOptions& opts) {
  if (opts.n_points < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "n_points must be >= 0");
  if (!(opts.self_collision_margin >= 0) || !std::isfinite(opts.self_collision_margin))
    fail(GRASPD_ERR_INVALID_ARGUMENT, "self_collision_margin must be finite and >= 0, got ", opts.self_collision_margin);
  auto h = std::make_unique<HandModel>();
  const std::vector<int> urdf_link = build_hand_tree(urdf, opts.base_link, *h);
  build_link_geometry(urdf, urdf_link, urdf_dir, opts.package_dirs, opts.visual, *h);
  sample_contact_points(opts.n_points, opts.seed, *h);
  build_link_sdfs(opts.link_sdf_resolution > 0 ? opts.link_sdf_resolution : 24, *h);
  h->self_collision_margin = opts.self_collision_margin;
  build_collision_pairs(*h, opts.extra_collision_pairs, opts.remove_collision_pairs);
  build_bounding_spheres(*h);
  return h;
}

}  // namespace graspd
