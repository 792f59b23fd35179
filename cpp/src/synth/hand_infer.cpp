#include "synth/hand_infer.hpp"

#include <algorithm>
#include <cmath>

#include "common/rng.hpp"
#include "kinematics/fk.hpp"

namespace graspd {
namespace {

constexpr int kSamples = 128;                 // configurations sampled for the closing effects
const double kCluster = std::cos(40 * M_PI / 180);  // chains within 40 degrees point the same way
const double kTurn = std::cos(45 * M_PI / 180);     // an axis within 45 degrees of normal or finger turns

// Fingertip links: links with points and no descendant with points.
std::vector<int> find_tips(const HandModel& h) {
  const int nl = h.num_links();
  std::vector<int> below(size_t(nl), 0);
  for (int l = nl - 1; l >= 0; --l) {
    if (h.link_point_begin[size_t(l) + 1] > h.link_point_begin[size_t(l)]) below[size_t(l)] += 1;
    if (l > 0 && below[size_t(l)]) below[size_t(h.link_parent[size_t(l)])] += 1;
  }
  std::vector<int> tips;
  for (int l = 0; l < nl; ++l) {
    if (h.link_point_begin[size_t(l) + 1] == h.link_point_begin[size_t(l)]) continue;
    bool leaf = true;
    for (int k = l + 1; k < nl; ++k)
      if (h.link_parent[size_t(k)] == l && below[size_t(k)]) leaf = false;
    if (leaf) tips.push_back(l);
  }
  return tips;
}

bool has_points(const HandModel& h, int l) { return h.link_point_begin[size_t(l) + 1] > h.link_point_begin[size_t(l)]; }

// Palm: the deepest common ancestor of the tips; one tip: its nearest ancestor with points.
int find_palm(const HandModel& h, const std::vector<int>& tips) {
  if (tips.empty()) return 0;
  auto ancestors = [&](int l) {
    std::vector<int> a;
    for (; l >= 0; l = h.link_parent[size_t(l)]) a.push_back(l);
    std::reverse(a.begin(), a.end());
    return a;
  };
  if (tips.size() == 1) {
    for (int l = h.link_parent[size_t(tips[0])]; l >= 0; l = h.link_parent[size_t(l)])
      if (has_points(h, l)) return l;
    return 0;
  }
  std::vector<int> common = ancestors(tips[0]);
  for (int t : tips) {
    const std::vector<int> a = ancestors(t);
    size_t k = 0;
    while (k < common.size() && k < a.size() && common[k] == a[k]) ++k;
    common.resize(k);
  }
  int palm = common.empty() ? 0 : common.back();
  if (std::find(tips.begin(), tips.end(), palm) != tips.end()) palm = std::max(h.link_parent[size_t(palm)], 0);
  return palm;
}

// Whether a dof moves link l relative to its ancestor a (a joint with a dof on the way up).
bool moves_relative_to(const HandModel& h, int l, int a) {
  for (; l > 0 && l != a; l = h.link_parent[size_t(l)])
    if (h.joints[size_t(l) - 1].dof >= 0) return true;
  return false;
}

// Points of the palm's rigid body, in the palm frame: its own and those of the links fixed
// to it (a palm whose geometry sits on a fixed child link, a fixed jaw).
std::vector<Vec3> palm_body_points(const HandModel& h, int palm) {
  std::vector<Pose> ps(size_t(h.num_links()));
  const std::vector<double> q(size_t(std::max(h.num_dofs(), 1)), 0.0);
  const double id[7] = {0, 0, 0, 0, 0, 0, 1};
  fk_link_poses(h, id, q.data(), ps.data());
  const Pose inv = ps[size_t(palm)].inverse();
  std::vector<Vec3> out;
  for (int l = 0; l < h.num_links(); ++l) {
    int a = l;
    while (a > 0 && a != palm && h.joints[size_t(a) - 1].dof < 0) a = h.link_parent[size_t(a)];
    if (a != palm) continue;
    const Pose rel = l == palm ? Pose() : inv * ps[size_t(l)];
    for (int i = h.link_point_begin[size_t(l)]; i < h.link_point_begin[size_t(l) + 1]; ++i)
      out.push_back(l == palm ? h.point_local[size_t(i)] : rel.apply(h.point_local[size_t(i)]));
  }
  return out;
}

Vec3 mean_of(const std::vector<Vec3>& pts) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : pts) c += p;
  return pts.empty() ? c : Vec3(c / double(pts.size()));
}

Vec3 link_centre_local(const HandModel& h, int l) {
  const int b = h.link_point_begin[size_t(l)], e = h.link_point_begin[size_t(l) + 1];
  Vec3 c = Vec3::Zero();
  for (int i = b; i < e; ++i) c += h.point_local[size_t(i)];
  return e > b ? Vec3(c / double(e - b)) : c;
}

// Tip centres in the palm frame at q.
struct TipKinematics {
  const HandModel& h;
  int palm;
  const std::vector<int>& tips;
  std::vector<Vec3> tip_local;
  std::vector<Pose> poses;
  TipKinematics(const HandModel& hh, int p, const std::vector<int>& t) : h(hh), palm(p), tips(t), poses(size_t(hh.num_links())) {
    for (int l : tips) tip_local.push_back(link_centre_local(h, l));
  }
  void operator()(const double* q, std::vector<Vec3>& out) {
    const double base[7] = {0, 0, 0, 0, 0, 0, 1};
    fk_link_poses(h, base, q, poses.data());
    const Pose inv = poses[size_t(palm)].inverse();
    out.resize(tips.size());
    for (size_t k = 0; k < tips.size(); ++k) out[k] = inv.apply(poses[size_t(tips[k])].apply(tip_local[k]));
  }
};

double spread(const std::vector<Vec3>& T) {
  double s = 0;
  for (size_t a = 0; a < T.size(); ++a)
    for (size_t b = a + 1; b < T.size(); ++b) s += (T[a] - T[b]).norm();
  return s;
}

}  // namespace

std::vector<Vec3> points_about(const HandModel& h, int palm, const Vec3& centre, const std::vector<double>& q) {
  std::vector<Pose> poses(static_cast<size_t>(h.num_links()));
  const double base[7] = {0, 0, 0, 0, 0, 0, 1};
  fk_link_poses(h, base, q.data(), poses.data());
  const Pose inv = poses[size_t(palm)].inverse();
  std::vector<Vec3> out(static_cast<size_t>(h.num_points()));
  for (int i = 0; i < h.num_points(); ++i)
    out[size_t(i)] = inv.apply(poses[size_t(h.point_link[size_t(i)])].apply(h.point_local[size_t(i)])) - centre;
  return out;
}

double hand_size(const HandModel& h, int palm, const Vec3& centre, const std::vector<double>& q) {
  double size = 0;
  for (const Vec3& p : points_about(h, palm, centre, q)) size = std::max(size, p.norm());
  return size > 0 ? size : 0.1;
}

HandInference infer_hand(const HandModel& h) {
  const int nl = h.num_links(), nd = h.num_dofs();
  HandInference r;
  r.tips = find_tips(h);
  r.palm_link = find_palm(h, r.tips);
  // Tips that no dof moves relative to the palm are part of it (a palm whose geometry sits
  // on a fixed child link, a fixed jaw), unless no tip moves at all. With two moving tips or
  // more the palm is their deepest common ancestor again (below a wrist the fixed tips hung
  // above); one moving tip keeps the palm (its nearest ancestor with points could lie on its
  // own chain).
  {
    std::vector<int> moving;
    for (int t : r.tips)
      if (moves_relative_to(h, t, r.palm_link)) moving.push_back(t);
    if (!moving.empty() && moving.size() < r.tips.size()) {
      r.tips = moving;
      if (moving.size() >= 2) r.palm_link = find_palm(h, r.tips);
    }
  }
  // Tips on the palm link itself (a hand of one link) are not fingers.
  r.tips.erase(std::remove(r.tips.begin(), r.tips.end(), r.palm_link), r.tips.end());
  const std::vector<Vec3> palm_pts = palm_body_points(h, r.palm_link);
  const size_t nt0 = r.tips.size();
  std::vector<double> lo(static_cast<size_t>(nd)), up(static_cast<size_t>(nd));
  r.neutral_q.resize(size_t(nd));
  for (int j = 0; j < nd; ++j) {
    lo[size_t(j)] = std::isfinite(h.dof_lower[size_t(j)]) ? h.dof_lower[size_t(j)] : -M_PI;
    up[size_t(j)] = std::isfinite(h.dof_upper[size_t(j)]) ? h.dof_upper[size_t(j)] : M_PI;
    r.neutral_q[size_t(j)] = std::clamp(0.0, h.dof_lower[size_t(j)], h.dof_upper[size_t(j)]);
  }
  // Each tip's chain below the palm: the dofs that move it, and its first moving joint.
  std::vector<std::vector<int>> chain(nt0);
  std::vector<int> chain_root(nt0, -1);  // link moved by the chain's first moving joint
  std::vector<int> dof_joint_link(static_cast<size_t>(nd), -1);  // link of the joint of dof j closest to the root
  for (size_t k = 0; k < nt0; ++k)
    for (int l = r.tips[k]; l > 0 && l != r.palm_link; l = h.link_parent[size_t(l)]) {
      const HandJoint& jt = h.joints[size_t(l) - 1];
      if (jt.dof < 0) continue;
      if (std::find(chain[k].begin(), chain[k].end(), jt.dof) == chain[k].end()) chain[k].push_back(jt.dof);
      chain_root[k] = l;
      if (dof_joint_link[size_t(jt.dof)] < 0 || l < dof_joint_link[size_t(jt.dof)]) dof_joint_link[size_t(jt.dof)] = l;
    }

  // One jaw against the palm (a fixed jaw on the palm link): the palm's points farthest out
  // along the jaw stand for a second, fixed fingertip.
  Vec3 fixed_tip = Vec3::Zero();
  const bool one_jaw = nt0 == 1 && !palm_pts.empty() && chain_root[0] > 0;
  if (one_jaw) {
    std::vector<Pose> ps(static_cast<size_t>(nl));
    const double id[7] = {0, 0, 0, 0, 0, 0, 1};
    fk_link_poses(h, id, r.neutral_q.data(), ps.data());
    const Pose inv = ps[size_t(r.palm_link)].inverse();
    const Vec3 root = inv.apply(ps[size_t(chain_root[0])].p);
    Vec3 dir = inv.apply(ps[size_t(r.tips[0])].apply(link_centre_local(h, r.tips[0]))) - root;
    dir = dir.norm() > 1e-9 ? Vec3(dir.normalized()) : Vec3::UnitZ();
    double smin = INFINITY, smax = -INFINITY;
    for (const Vec3& x : palm_pts) {
      const double sp = (x - root).dot(dir);
      smin = std::min(smin, sp), smax = std::max(smax, sp);
    }
    int cnt = 0;
    for (const Vec3& x : palm_pts)
      if ((x - root).dot(dir) >= smax - 0.2 * (smax - smin)) fixed_tip += x, ++cnt;
    fixed_tip /= double(std::max(cnt, 1));
    r.tips.push_back(r.palm_link);
    chain.emplace_back();
    chain_root.push_back(chain_root[0]);  // its direction from the same joint as the jaw
  }
  const size_t nt = r.tips.size();

  // Closing effect of each dof: how much moving it up its range brings the tips together
  // (minus the change of the sum of pairwise tip distances), averaged over sampled
  // configurations; and where each tip's workspace lies relative to the neutral pose.
  TipKinematics tipk(h, r.palm_link, r.tips);
  if (one_jaw) tipk.tip_local.back() = fixed_tip;
  std::vector<Vec3> T0, Tp, Tm;
  tipk(r.neutral_q.data(), T0);
  std::vector<double> effect(size_t(nd), 0.0);
  std::vector<Vec3> work(nt, Vec3::Zero());
  Rng rng(0x6772617370ull);
  std::vector<double> q(static_cast<size_t>(nd));
  for (int m = 0; m < kSamples; ++m) {
    for (int j = 0; j < nd; ++j) q[size_t(j)] = lo[size_t(j)] + rng.uniform() * (up[size_t(j)] - lo[size_t(j)]);
    tipk(q.data(), Tp);
    for (size_t k = 0; k < nt; ++k) work[k] += (Tp[k] - T0[k]) / double(kSamples);
    for (int j = 0; j < nd; ++j) {
      const double range = up[size_t(j)] - lo[size_t(j)], d = 1e-4 * range, qj = q[size_t(j)];
      q[size_t(j)] = qj + d;
      tipk(q.data(), Tp);
      q[size_t(j)] = qj - d;
      tipk(q.data(), Tm);
      q[size_t(j)] = qj;
      effect[size_t(j)] -= (spread(Tp) - spread(Tm)) / (2 * d) * range / double(kSamples);
    }
  }

  // Where each chain points at q: its base joint to its tip (a jaw that slides: across its
  // slide); poses and T are filled for q.
  std::vector<Vec3> u(nt, Vec3::Zero());
  std::vector<Pose> poses(static_cast<size_t>(nl));
  const double base[7] = {0, 0, 0, 0, 0, 0, 1};
  const Vec3 palm_c = mean_of(palm_pts);
  Pose palm_inv;
  auto directions = [&](const std::vector<double>& q, std::vector<Vec3>& T) {
    tipk(q.data(), T);
    fk_link_poses(h, base, q.data(), poses.data());
    palm_inv = poses[size_t(r.palm_link)].inverse();
    for (size_t k = 0; k < nt; ++k) {
      if (chain_root[k] < 0) {
        u[k] = T[k] - palm_c;
      } else {
        const Pose& J = poses[size_t(chain_root[k])];
        const HandJoint& jt = h.joints[size_t(chain_root[k]) - 1];
        u[k] = T[k] - palm_inv.apply(J.p);
        if (jt.type == UrdfJoint::Prismatic) {
          const Vec3 a = (palm_inv.R * (J.R * jt.axis)).normalized();
          u[k] -= u[k].dot(a) * a;
        }
      }
      if (u[k].norm() > 1e-9) u[k].normalize();
    }
  };
  auto mean_finger_direction = [&](const std::vector<Vec3>& T) {
    Vec3 d = Vec3::Zero();
    for (size_t k = 0; k < nt; ++k)
      if (r.tip_is_finger[k]) d += u[k];
    if (!(d.norm() > 1e-9)) d = nt ? Vec3(T[0] - palm_c) : Vec3::UnitZ();
    if (!(d.norm() > 1e-9)) d = Vec3::UnitZ();
    return Vec3(d.normalized());
  };
  // Fingers: the chains that point (at the neutral pose) the same way as most others; a
  // thumb that points elsewhere does not pull the frame.
  directions(r.neutral_q, T0);
  size_t best = 0;
  int best_count = -1;
  for (size_t a = 0; a < nt; ++a) {
    int c = 0;
    for (size_t b = 0; b < nt; ++b) c += u[a].dot(u[b]) > kCluster;
    if (c > best_count) best = a, best_count = c;
  }
  r.tip_is_finger.assign(nt, 0);
  for (size_t k = 0; k < nt; ++k)
    if (u[k].dot(u[best]) > kCluster) r.tip_is_finger[k] = 1;
  Vec3 fd = mean_finger_direction(T0);
  // The hand opened: every dof that brings the tips together 10% in from its opening limit,
  // except twists about the finger direction (which swing a bent finger sideways) and
  // unbounded dofs (neutral). The finger direction and normal are taken there: a neutral
  // pose may be a fist.
  double emax = 0;
  for (double e : effect) emax = std::max(emax, std::abs(e));
  std::vector<double> sg(static_cast<size_t>(nd), 0.0), q_wide = r.neutral_q;
  for (int j = 0; j < nd; ++j) {
    const double e = effect[size_t(j)], range = up[size_t(j)] - lo[size_t(j)];
    const int l = dof_joint_link[size_t(j)];
    const bool twist = l > 0 && h.joints[size_t(l) - 1].type != UrdfJoint::Prismatic &&
                       std::abs((palm_inv.R * (poses[size_t(l)].R * h.joints[size_t(l) - 1].axis)).dot(fd)) > kTurn;
    const bool bounded = std::isfinite(h.dof_lower[size_t(j)]) && std::isfinite(h.dof_upper[size_t(j)]);
    sg[size_t(j)] = std::abs(e) >= 0.05 * emax && bounded && !twist ? (e > 0 ? 1.0 : -1.0) : 0.0;
    if (sg[size_t(j)] != 0) q_wide[size_t(j)] = sg[size_t(j)] > 0 ? lo[size_t(j)] + 0.1 * range : up[size_t(j)] - 0.1 * range;
  }
  directions(q_wide, T0);
  fd = mean_finger_direction(T0);

  // Normal: the way the fingertips move when those dofs close by 10% of their range from the
  // opened hand, across the finger direction. Motions that cancel (jaws closing toward each
  // other) make a gripper: it approaches along the jaws.
  std::vector<double> q_close = q_wide;
  for (int j = 0; j < nd; ++j) q_close[size_t(j)] += 0.1 * sg[size_t(j)] * (up[size_t(j)] - lo[size_t(j)]);
  std::vector<Vec3> Tclose;
  tipk(q_close.data(), Tclose);
  Vec3 w = Vec3::Zero();
  double w_sum = 0;
  for (size_t k = 0; k < nt; ++k)
    if (r.tip_is_finger[k]) {
      const Vec3 d = Tclose[k] - T0[k];  // T0: the tips of the opened hand
      const Vec3 p = d - d.dot(fd) * fd;
      w += p;
      w_sum += p.norm();
    }
  // A jaw closing on a fixed jaw that points the same way is a gripper too.
  const bool jaw_pair = one_jaw && r.tip_is_finger[0] && r.tip_is_finger[1];
  // So is a hand whose thumbs close against its fingers: the motions of all tips, across the
  // mean direction of all chains, cancel (a three-jaw gripper, two fingers against one, whose
  // fingers alone do not). Its jaws are the tips on either side of that motion (each tip's
  // side: the sign of its motion along the largest one); it approaches between the two
  // sides' mean directions, each weighing the same, and its grasp axis joins their tips.
  const bool over_palm = !jaw_pair && w.norm() > 0.5 * w_sum && w.norm() > 1e-9;
  // Each tip's closing motion (opened hand to Tclose) across a unit axis; largest: the index
  // of the longest.
  auto motions_across = [&](const Vec3& axis, size_t& largest) {
    std::vector<Vec3> p(nt);
    largest = 0;
    for (size_t k = 0; k < nt; ++k) {
      const Vec3 d = Tclose[k] - T0[k];
      p[k] = d - d.dot(axis) * axis;
      if (p[k].norm() > p[largest].norm()) largest = k;
    }
    return p;
  };
  bool thumbs_cancel = false;
  Vec3 jaw_dir = Vec3::Zero(), jaw_axis = Vec3::Zero();
  if (over_palm && std::find(r.tip_is_finger.begin(), r.tip_is_finger.end(), 0) != r.tip_is_finger.end()) {
    Vec3 mean_dir = Vec3::Zero();
    for (size_t k = 0; k < nt; ++k) mean_dir += u[k];
    if (mean_dir.norm() > 1e-9) {
      mean_dir.normalize();
      size_t largest = 0;
      const std::vector<Vec3> p = motions_across(mean_dir, largest);
      Vec3 wa = Vec3::Zero();
      double wa_sum = 0;
      for (size_t k = 0; k < nt; ++k) wa += p[k], wa_sum += p[k].norm();
      thumbs_cancel = wa_sum > 1e-9 && wa.norm() <= 0.5 * wa_sum;
      Vec3 dir[2] = {Vec3::Zero(), Vec3::Zero()}, at[2] = {Vec3::Zero(), Vec3::Zero()};
      int count[2] = {0, 0}, side_of_first = -1;
      for (size_t k = 0; k < nt && thumbs_cancel; ++k) {
        const double along = p[k].dot(p[largest]);
        if (std::abs(along) <= 1e-3 * p[largest].squaredNorm()) continue;  // a tip that does not close
        const int side = along > 0 ? 0 : 1;
        if (side_of_first < 0) side_of_first = side;
        dir[side] += u[k], at[side] += T0[k], ++count[side];
      }
      if (count[0] && count[1] && dir[0].norm() > 1e-9 && dir[1].norm() > 1e-9) {
        jaw_dir = dir[0].normalized() + dir[1].normalized();
        // From the side of more tips to the other (a tie: from the side of the first tip).
        const int from = count[0] != count[1] ? (count[0] > count[1] ? 0 : 1) : side_of_first;
        jaw_axis = at[1 - from] / double(count[1 - from]) - at[from] / double(count[from]);
      }
      if (!(jaw_dir.norm() > 1e-9)) jaw_dir = mean_dir;
      jaw_dir.normalize();
    }
  }
  if (over_palm && !thumbs_cancel) {
    r.normal = w.normalized();
    r.finger = fd;
  } else {
    r.gripper = true;
    if (thumbs_cancel) fd = jaw_dir;
    r.normal = fd;
    Vec3 across = Vec3::Zero();
    double far = -1;
    if (thumbs_cancel && jaw_axis.norm() > 1e-9) {
      across = jaw_axis;
    } else if (nt >= 3 && !one_jaw) {
      // Three or more jaws (a Barrett-like hand): the line they close along, the tips' closing
      // motions across the approach, each turned to the side of the largest one.
      size_t largest = 0;
      const std::vector<Vec3> p = motions_across(fd, largest);
      for (size_t k = 0; k < nt; ++k) across += p[k].dot(p[largest]) >= 0 ? p[k] : Vec3(-p[k]);
    } else {
      for (size_t a = 0; a < nt; ++a)
        for (size_t b = a + 1; b < nt; ++b)
          if ((T0[a] - T0[b]).norm() > far) far = (T0[a] - T0[b]).norm(), across = T0[a] - T0[b];
    }
    across -= across.dot(fd) * fd;
    if (!(across.norm() > 1e-9)) {  // one jaw (against the palm): across = its motion
      for (size_t k = 0; k < nt; ++k) across += work[k] - work[k].dot(fd) * fd;
    }
    r.finger = across.norm() > 1e-9 ? Vec3(across.normalized()) : Vec3(fd.unitOrthogonal());
  }
  // Centre: the centre of the palm's points no farther than a finger's length behind the fingers'
  // bases (not a forearm the palm link may carry), moved onto its face along the normal.
  {
    Vec3 base_mean = Vec3::Zero();
    double length = 0;
    int nf = 0;
    for (size_t k = 0; k < nt; ++k)
      if (r.tip_is_finger[k] && chain_root[k] > 0) {
        const Vec3 b = palm_inv.apply(poses[size_t(chain_root[k])].p);
        base_mean += b;
        length += (T0[k] - b).dot(fd);
        ++nf;
      }
    Vec3 c = Vec3::Zero();
    int nc = 0;
    if (nf > 0 && length > 0) {
      base_mean /= double(nf);
      length /= double(nf);
      for (const Vec3& x : palm_pts) {
        const double s = (x - base_mean).dot(fd);
        if (s >= -length) c += x, ++nc;
      }
    }
    c = nc > 0 ? Vec3(c / double(nc)) : palm_c;
    double off = 0;
    for (const Vec3& x : palm_pts) {
      const double s = nc > 0 ? (x - base_mean).dot(fd) : -1.0;
      if (nc == 0 || s >= -length) off = std::max(off, (x - c).dot(r.normal));
    }
    r.center = c + off * r.normal;
  }

  // Roles and closing signs.
  r.role.assign(size_t(nd), DofRole::Inactive);
  r.close_sign.assign(size_t(nd), 0);
  std::vector<int> in_finger(size_t(nd), 0), in_thumb(size_t(nd), 0), thumb_first(size_t(nd), 0);
  for (size_t k = 0; k < nt; ++k) {
    for (int j : chain[k]) (r.tip_is_finger[k] ? in_finger : in_thumb)[size_t(j)] = 1;
    if (!r.tip_is_finger[k] && chain_root[k] > 0) {
      // The thumb's first dof that turns about the normal or the finger direction opposes it.
      int first = -1;
      for (int l = r.tips[k]; l > 0 && l != r.palm_link; l = h.link_parent[size_t(l)]) {
        const HandJoint& jt = h.joints[size_t(l) - 1];
        if (jt.dof < 0 || jt.type == UrdfJoint::Prismatic) continue;
        const Vec3 a = palm_inv.R * (poses[size_t(l)].R * jt.axis);
        if (std::abs(a.dot(r.normal)) > kTurn || std::abs(a.dot(r.finger)) > kTurn) first = jt.dof;
      }
      if (first >= 0) thumb_first[size_t(first)] = 1;
    }
  }
  for (int j = 0; j < nd; ++j) {
    if (!in_finger[size_t(j)] && !in_thumb[size_t(j)]) continue;
    const int l = dof_joint_link[size_t(j)];
    const HandJoint& jt = h.joints[size_t(l) - 1];
    const Vec3 a = palm_inv.R * (poses[size_t(l)].R * jt.axis);
    // A finger's twist turns it about its own direction (u, at the opened hand), not about the
    // mean finger direction: a finger splayed from the others (TIAGo's index, 30 degrees out
    // and abducted) bends about an axis near the mean direction.
    Vec3 own = r.finger;
    for (size_t k = 0; k < nt; ++k)
      if (r.tip_is_finger[k] && std::find(chain[k].begin(), chain[k].end(), j) != chain[k].end()) {
        own = u[k];
        break;
      }
    const bool turn = jt.type != UrdfJoint::Prismatic &&
                      (std::abs(a.dot(r.normal)) > kTurn || std::abs(a.dot(r.gripper ? r.finger : own)) > kTurn);
    const double e = effect[size_t(j)];
    if (thumb_first[size_t(j)] && !in_finger[size_t(j)]) r.role[size_t(j)] = DofRole::Oppose;
    else if ((turn && in_finger[size_t(j)]) || std::abs(e) < 0.05 * emax) r.role[size_t(j)] = DofRole::Spread;
    else r.role[size_t(j)] = DofRole::Close;
    if (r.role[size_t(j)] != DofRole::Spread && std::abs(e) > 0) r.close_sign[size_t(j)] = e > 0 ? 1 : -1;
  }

  // Open pre-shape: closing dofs 10% of their range in from the opening limit, spreads
  // neutral; then each thumb opposition dof where its tip stands half of its reach out of
  // the palm along the normal.
  r.open_q = r.neutral_q;
  r.closed_q = r.neutral_q;
  r.size = hand_size(h, r.palm_link, r.center, r.open_q);
  for (int j = 0; j < nd; ++j) {
    const bool bounded = std::isfinite(h.dof_lower[size_t(j)]) && std::isfinite(h.dof_upper[size_t(j)]);
    if (r.role[size_t(j)] != DofRole::Close || !bounded || !r.close_sign[size_t(j)]) continue;
    const double L = h.dof_lower[size_t(j)], U = h.dof_upper[size_t(j)];
    r.open_q[size_t(j)] = r.close_sign[size_t(j)] > 0 ? L + 0.1 * (U - L) : U - 0.1 * (U - L);
    r.closed_q[size_t(j)] = r.close_sign[size_t(j)] > 0 ? U : L;
  }
  for (int j = 0; j < nd; ++j) {
    if (r.role[size_t(j)] != DofRole::Oppose) continue;
    constexpr int kGrid = 33;
    double hv[kGrid], vals[kGrid], hmin = INFINITY, hmax = -INFINITY;
    std::vector<double> qq = r.open_q;
    std::vector<Vec3> T;
    for (int g = 0; g < kGrid; ++g) {
      vals[g] = lo[size_t(j)] + (up[size_t(j)] - lo[size_t(j)]) * g / (kGrid - 1);
      qq[size_t(j)] = vals[g];
      tipk(qq.data(), T);
      hv[g] = -INFINITY;
      for (size_t k = 0; k < nt; ++k)
        if (!r.tip_is_finger[k] && std::find(chain[k].begin(), chain[k].end(), j) != chain[k].end())
          hv[g] = std::max(hv[g], (T[k] - r.center).dot(r.normal));
      hmin = std::min(hmin, hv[g]);
      hmax = std::max(hmax, hv[g]);
    }
    if (!(hmax - hmin > 0.02 * r.size)) continue;  // turning it barely moves the tip: keep neutral
    const double target = hmin + 0.5 * (hmax - hmin);
    int pick = -1;
    for (int g = 0; g < kGrid; ++g) {
      const double d = std::abs(hv[g] - target), dn = std::abs(vals[g] - r.neutral_q[size_t(j)]);
      if (pick < 0 || d < std::abs(hv[pick] - target) - 1e-6 ||
          (std::abs(d - std::abs(hv[pick] - target)) <= 1e-6 && dn < std::abs(vals[pick] - r.neutral_q[size_t(j)])))
        pick = g;
    }
    r.open_q[size_t(j)] = r.closed_q[size_t(j)] = vals[pick];
  }

  r.size = hand_size(h, r.palm_link, r.center, r.open_q);
  return r;
}

}  // namespace graspd
