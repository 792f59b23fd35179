#include "synth/approach.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "kinematics/fk.hpp"

namespace graspd {

namespace {

double clamp_dof(const HandModel& h, int j, double v) {
  return std::min(std::max(v, h.dof_lower[size_t(j)]), h.dof_upper[size_t(j)]);
}

// The way of each closing dof from q to its limit toward opening (toward = -1) or toward closing
// (+1), a quarter turn (revolute) / 5 cm (prismatic) where that side is unbounded; 0 for the
// other dofs and for one already at or beyond that limit. See grasp_approach.
std::vector<double> dof_way(const HandModel& h, const std::vector<int>& close_sign, const double* q, int toward) {
  std::vector<double> way(size_t(h.num_dofs()), 0.0);
  std::vector<char> prismatic(way.size(), 0);
  for (const HandJoint& jt : h.joints)
    if (jt.dof >= 0 && !jt.is_mimic) prismatic[size_t(jt.dof)] = jt.type == UrdfJoint::Prismatic;
  for (int j = 0; j < h.num_dofs(); ++j) {
    const int d = toward * close_sign[size_t(j)];  // the sign of the motion toward that limit
    if (d == 0) continue;
    const double limit = d > 0 ? h.dof_upper[size_t(j)] : h.dof_lower[size_t(j)];
    const double w = std::isfinite(limit) ? limit - q[j] : d * (prismatic[size_t(j)] ? 0.05 : 0.5 * M_PI);
    if (w * d > 0) way[size_t(j)] = w;
  }
  return way;
}

// Fingers: for each link, the opening dofs on its way from the root belong together. Returns
// the finger of each dof (-1 for dofs that do not open) and of each link (-1: moved by none).
int group_fingers(const HandModel& h, const std::vector<double>& way, std::vector<int>& dof_finger,
                  std::vector<int>& link_finger) {
  const int nd = h.num_dofs(), nl = h.num_links();
  std::vector<int> parent(static_cast<size_t>(nd));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[size_t(a)] != a) a = parent[size_t(a)] = parent[size_t(parent[size_t(a)])];
    return a;
  };
  std::vector<int> top(size_t(nl), -1);  // an opening dof on the link's way from the root
  for (int l = 1; l < nl; ++l) {
    const HandJoint& jt = h.joints[size_t(l) - 1];
    top[size_t(l)] = top[size_t(h.link_parent[size_t(l)])];
    if (jt.dof >= 0 && jt.multiplier != 0.0 && way[size_t(jt.dof)] != 0.0) {
      if (top[size_t(l)] >= 0) parent[size_t(find(jt.dof))] = find(top[size_t(l)]);
      top[size_t(l)] = jt.dof;
    }
  }
  dof_finger.assign(size_t(nd), -1);
  std::vector<int> id(size_t(nd), -1);
  int n = 0;
  for (int j = 0; j < nd; ++j) {
    if (way[size_t(j)] == 0.0) continue;
    int& r = id[size_t(find(j))];
    if (r < 0) r = n++;
    dof_finger[size_t(j)] = r;
  }
  link_finger.assign(size_t(nl), -1);
  for (int l = 0; l < nl; ++l)
    if (top[size_t(l)] >= 0) link_finger[size_t(l)] = dof_finger[size_t(top[size_t(l)])];
  return n;
}

// Smallest signed distance [m] of finger f's contact points at (base, q); +inf without points.
double finger_phi(const HandModel& h, const SdfGrid& g, const std::vector<int>& link_finger, int f,
                  const double* base, const std::vector<double>& q, std::vector<Pose>& poses) {
  fk_link_poses(h, base, q.data(), poses.data());
  double m = std::numeric_limits<double>::infinity();
  for (int l = 0; l < h.num_links(); ++l) {
    if (link_finger[size_t(l)] != f) continue;
    for (int i = h.link_point_begin[size_t(l)]; i < h.link_point_begin[size_t(l) + 1]; ++i)
      m = std::min(m, sdf_sample<false>(g, link_point(poses[size_t(l)], h.point_local[size_t(i)])).phi);
  }
  return m;
}

// Largest distance [m] finger f's contact points move from p0 (their positions at the grasp) at (base, q).
double finger_travel(const HandModel& h, const std::vector<int>& link_finger, int f, const double* base,
                     const std::vector<double>& q, const std::vector<Vec3>& p0, std::vector<Pose>& poses) {
  fk_link_poses(h, base, q.data(), poses.data());
  double m = 0;
  for (int l = 0; l < h.num_links(); ++l) {
    if (link_finger[size_t(l)] != f) continue;
    for (int i = h.link_point_begin[size_t(l)]; i < h.link_point_begin[size_t(l) + 1]; ++i)
      m = std::max(m, (link_point(poses[size_t(l)], h.point_local[size_t(i)]) - p0[size_t(i)]).norm());
  }
  return m;
}

// Each finger's squeeze at least `travel` (see grasp_approach): fingers grouped by the dofs that can close.
void squeeze_travel(const HandModel& h, const std::vector<int>& close_sign, const double* base, const double* q,
                    double travel, std::vector<double>& squeeze) {
  const int nd = h.num_dofs();
  const std::vector<double> range = dof_way(h, close_sign, q, +1);
  std::vector<int> dof_finger, link_finger;
  const int nf = group_fingers(h, range, dof_finger, link_finger);
  std::vector<Pose> poses(size_t(h.num_links()));
  fk_link_poses(h, base, q, poses.data());
  std::vector<Vec3> p0(h.point_local.size());
  for (int l = 0; l < h.num_links(); ++l)
    for (int i = h.link_point_begin[size_t(l)]; i < h.link_point_begin[size_t(l) + 1]; ++i)
      p0[size_t(i)] = link_point(poses[size_t(l)], h.point_local[size_t(i)]);
  std::vector<double> trial(static_cast<size_t>(nd));
  std::vector<char> has_points(size_t(nf), 0);
  for (int l = 0; l < h.num_links(); ++l)
    if (link_finger[size_t(l)] >= 0 && h.link_point_begin[size_t(l) + 1] > h.link_point_begin[size_t(l)])
      has_points[size_t(link_finger[size_t(l)])] = 1;
  for (int f = 0; f < nf; ++f) {
    if (!has_points[size_t(f)]) continue;  // nothing to measure the travel by: the share's squeeze
    trial.assign(q, q + nd);
    for (int j = 0; j < nd; ++j)
      if (dof_finger[size_t(j)] == f) trial[size_t(j)] = squeeze[size_t(j)];
    const double by_share = finger_travel(h, link_finger, f, base, trial, p0, poses);
    if (by_share >= travel) continue;  // the share presses enough
    auto at = [&](double t) {
      for (int j = 0; j < nd; ++j) {
        if (dof_finger[size_t(j)] != f) continue;
        const double limit = close_sign[size_t(j)] > 0 ? h.dof_upper[size_t(j)] : h.dof_lower[size_t(j)];
        // at t = 1 the limit itself (q + (limit - q) can miss it by an ulp)
        trial[size_t(j)] = t >= 1.0 && std::isfinite(limit) ? limit : clamp_dof(h, j, q[j] + t * range[size_t(j)]);
      }
      return finger_travel(h, link_finger, f, base, trial, p0, poses);
    };
    double t = 1.0;
    if (at(1.0) > travel) {  // bisection on the share of the range: travel grows along the closing path
      double lo = 0.0, hi = 1.0;
      for (int k = 0; k < 40; ++k) {
        const double mid = 0.5 * (lo + hi);
        (at(mid) < travel ? lo : hi) = mid;
      }
      t = hi;
    }
    if (at(t) <= by_share) continue;  // the closing path goes no farther (an unbounded side's quarter turn)
    for (int j = 0; j < nd; ++j)
      if (dof_finger[size_t(j)] == f) squeeze[size_t(j)] = trial[size_t(j)];
  }
}

}  // namespace

Approach grasp_approach(const HandModel& h, const SdfGrid& g, const std::vector<int>& close_sign,
                        const double* base, const double* q, const ApproachOptions& o) {
  const int nd = h.num_dofs();
  const std::vector<double> way = dof_way(h, close_sign, q, -1);
  std::vector<int> dof_finger, link_finger;
  const int nf = group_fingers(h, way, dof_finger, link_finger);
  const std::vector<double> qg(q, q + nd);
  std::vector<Pose> poses(size_t(h.num_links()));
  Approach a;
  a.pregrasp = qg;
  const double f0 = std::min(std::max(o.open_min, 0.0), 1.0), df = o.open_step > 0 ? o.open_step : 1.0;
  std::vector<double> trial(static_cast<size_t>(nd));
  for (int f = 0; f < nf; ++f) {  // fingers move disjoint links: each is tested alone
    a.depth_grasp = std::max(a.depth_grasp, -finger_phi(h, g, link_finger, f, base, qg, poses));
    for (int k = 0;; ++k) {
      const double share = std::min(1.0, f0 + k * df);
      trial = qg;
      for (int j = 0; j < nd; ++j)
        if (dof_finger[size_t(j)] == f) trial[size_t(j)] = clamp_dof(h, j, q[j] + share * way[size_t(j)]);
      const double m = finger_phi(h, g, link_finger, f, base, trial, poses);
      if (m >= o.clearance || share >= 1.0) {
        for (int j = 0; j < nd; ++j)
          if (dof_finger[size_t(j)] == f) a.pregrasp[size_t(j)] = trial[size_t(j)];
        a.open_fraction = std::max(a.open_fraction, share);
        a.depth_pregrasp = std::max(a.depth_pregrasp, -m);
        break;
      }
    }
  }
  a.squeeze.resize(size_t(nd));
  for (int j = 0; j < nd; ++j) a.squeeze[size_t(j)] = clamp_dof(h, j, q[j] - o.squeeze * way[size_t(j)]);
  if (o.squeeze > 0 && o.squeeze_travel > 0) squeeze_travel(h, close_sign, base, q, o.squeeze_travel, a.squeeze);
  return a;
}

}  // namespace graspd
