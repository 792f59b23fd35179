// A block of hand contact points of one link in structure-of-arrays form, with their
// SDF samples: positions first (transform_points), then every sample at once
// (the block sampler), then the contact kernels over the block. Short loops over
// independent points let the CPU overlap their long dependency chains.
#pragma once
#include <algorithm>

#include "common/error.hpp"
#include "contact/contact_block.hpp"
#include "kinematics/hand_model.hpp"
#include "kinematics/transform_points.hpp"
#include "sdf/grid_sample_block.hpp"

namespace graspd {

constexpr int kPointBlock = 64;

struct PointBlock {
  double x[kPointBlock], y[kPointBlock], z[kPointBlock];  // positions [m]
  double phi[kPointBlock], gx[kPointBlock], gy[kPointBlock], gz[kPointBlock];
  // Second-derivative fields (filled when asked for).
  double txy[kPointBlock], txz[kPointBlock], tyz[kPointBlock], ex[kPointBlock], ey[kPointBlock],
      ez[kPointBlock], dist[kPointBlock];
  unsigned char in[kPointBlock];
  int n = 0;
  SdfBlockHessian hessian() {
    SdfBlockHessian H;
    H.txy = txy, H.txz = txz, H.tyz = tyz, H.ex = ex, H.ey = ey, H.ez = ez, H.dist = dist, H.in = in;
    return H;
  }
  // Points [begin, end) of the model (all on one link, posed by T).
  void fill(const HandModel& h, const SdfGrid& g, const Pose& T, int begin, int end, bool with_hessian) {
    n = end - begin;
    const size_t np = h.point_local.size();
    const double* L = h.point_local_soa.data() + begin;
    transform_points(T, n, L, L + np, L + 2 * np, x, y, z);
    const SdfBlockHessian H = hessian();
    sdf_sample_block(g, n, x, y, z, phi, gx, gy, gz, with_hessian ? &H : nullptr);
  }
  // The block as the contact kernels' input (second-derivative fields as filled).
  ContactPoints points() const {
    return ContactPoints{n, x, y, z, phi, gx, gy, gz, txy, txz, tyz, ex, ey, ez, dist, in};
  }
};

// Calls visit(l, i0, block) for every block of every link, in point order.
template <typename Visit>
void for_each_point_block(const HandModel& h, const SdfGrid& g, const Pose* poses, bool with_hessian,
                          Visit visit) {
  if (h.point_local_soa.size() != 3 * h.point_local.size())
    fail(GRASPD_ERR_INTERNAL, "hand model: point_local_soa does not hold the contact points (built outside build_hand?)");
  PointBlock b;
  for (int l = 0; l < h.num_links(); ++l) {
    const int end = h.link_point_begin[l + 1];
    for (int i0 = h.link_point_begin[l]; i0 < end; i0 += kPointBlock) {
      b.fill(h, g, poses[l], i0, std::min(i0 + kPointBlock, end), with_hessian);
      visit(l, i0, b);
    }
  }
}

}  // namespace graspd
