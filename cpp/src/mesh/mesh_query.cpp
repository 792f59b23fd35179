#include "mesh/mesh_query.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"
#include "mesh/triangle_distance.hpp"

namespace graspd {
namespace {
constexpr int kLeafSize = 8;

double box_distance2(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const Vec3 d = (lo - p).cwiseMax(0.0).cwiseMax(p - hi);
  return d.squaredNorm();
}

// Signed solid angle of triangle (a, b, c) seen from p (van Oosterom & Strackee).
double solid_angle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 A = a - p, B = b - p, C = c - p;
  const double la = A.norm(), lb = B.norm(), lc = C.norm();
  const double num = A.dot(B.cross(C));
  const double den = la * lb * lc + A.dot(B) * lc + B.dot(C) * la + C.dot(A) * lb;
  return 2.0 * std::atan2(num, den);
}
}  // namespace

MeshQuery::MeshQuery(TriMesh mesh) : mesh_(std::move(mesh)) {
  validate_mesh(mesh_, "mesh");
  if (mesh_.faces.size() >= (size_t(1) << 31)) fail(GRASPD_ERR_INVALID_ARGUMENT, "mesh has too many faces");
  order_.resize(mesh_.faces.size());
  for (size_t i = 0; i < order_.size(); ++i) order_[i] = int(i);
  nodes_.reserve(2 * order_.size() / kLeafSize + 2);
  build(0, int(order_.size()));
}

int MeshQuery::build(int begin, int end) {
  const int id = int(nodes_.size());
  nodes_.emplace_back();
  Node n;
  n.lo = Vec3::Constant(INFINITY);
  n.hi = Vec3::Constant(-INFINITY);
  n.normal_area = Vec3::Zero();
  Vec3 csum = Vec3::Zero();
  double asum = 0;
  for (int i = begin; i < end; ++i) {
    const auto& f = mesh_.faces[order_[i]];
    const Vec3 &a = mesh_.vertices[f[0]], &b = mesh_.vertices[f[1]], &c = mesh_.vertices[f[2]];
    n.lo = n.lo.cwiseMin(a).cwiseMin(b).cwiseMin(c);
    n.hi = n.hi.cwiseMax(a).cwiseMax(b).cwiseMax(c);
    const Vec3 an = 0.5 * (b - a).cross(c - a);
    const double area = an.norm();
    n.normal_area += an;
    csum += area * (a + b + c) / 3.0;
    asum += area;
  }
  n.centre = asum > 0 ? Vec3(csum / asum) : Vec3(0.5 * (n.lo + n.hi));
  n.radius = 0;
  for (int i = begin; i < end; ++i)
    for (int k = 0; k < 3; ++k)
      n.radius = std::max(n.radius, (mesh_.vertices[mesh_.faces[order_[i]][k]] - n.centre).norm());
  if (end - begin <= kLeafSize) {
    n.begin = begin;
    n.end = end;
    nodes_[id] = n;
    return id;
  }
  // Split at the median of the longest axis of the centroid bounds.
  int axis;
  (n.hi - n.lo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  auto centroid = [&](int f) {
    const auto& t = mesh_.faces[f];
    return mesh_.vertices[t[0]][axis] + mesh_.vertices[t[1]][axis] + mesh_.vertices[t[2]][axis];
  };
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int x, int y) { return centroid(x) < centroid(y); });
  nodes_[id] = n;
  const int l = build(begin, mid);
  const int r = build(mid, end);
  nodes_[id].left = l;
  nodes_[id].right = r;
  return id;
}

MeshQuery::Closest MeshQuery::closest(const Vec3& p) const {
  Closest best{INFINITY, Vec3::Zero(), -1};
  double best2 = INFINITY;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (box_distance2(p, n.lo, n.hi) > best2) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const auto& f = mesh_.faces[order_[i]];
        Vec3 q;
        const double d2 = closest_point_triangle(p, mesh_.vertices[f[0]], mesh_.vertices[f[1]], mesh_.vertices[f[2]], &q);
        if (d2 < best2) {
          best2 = d2;
          best.point = q;
          best.face = order_[i];
        }
      }
      continue;
    }
    // Visit the nearer child first (pushed last).
    const Node &L = nodes_[n.left], &R = nodes_[n.right];
    const double dl = box_distance2(p, L.lo, L.hi), dr = box_distance2(p, R.lo, R.hi);
    if (dl < dr) {
      stack[top++] = n.right;
      stack[top++] = n.left;
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  if (best.face < 0) {  // distances overflowed (|p| ~ 1e154): any face is as close
    best.face = 0;
    best.point = mesh_.vertices[mesh_.faces[0][0]];
  }
  best.dist = std::sqrt(best2);
  return best;
}

namespace {

// Entry parameter of the ray o + t d into the box [lo, hi] within (t_min, t_max), or INFINITY.
double slab_entry(const Vec3& o, const Vec3& inv_d, const Vec3& lo, const Vec3& hi, double t_min, double t_max) {
  double t0 = t_min, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    double ta = (lo[a] - o[a]) * inv_d[a], tb = (hi[a] - o[a]) * inv_d[a];
    if (std::isnan(ta) || std::isnan(tb)) {  // d[a] = 0 with o[a] on a face: inside that slab
      if (o[a] < lo[a] || o[a] > hi[a]) return INFINITY;
      continue;
    }
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb + 1e-12 * std::abs(tb));  // widened: a rounded exit must not cull a hit on the box's face
    if (t0 > t1) return INFINITY;
  }
  return t0;
}

// Moller-Trumbore: the ray parameter of the hit with triangle (a, b, c), or INFINITY. The
// barycentric bounds admit 1e-12 of rounding, so that a ray through an edge shared by two
// triangles meets at least one; a degenerate (zero-area) triangle, or a ray in its plane, is
// never hit.
double ray_triangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  constexpr double kEdge = 1e-12;
  const Vec3 e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (!(det * det > 1e-28 * e1.squaredNorm() * e2.squaredNorm() * d.squaredNorm())) return INFINITY;
  const double inv = 1.0 / det;
  const Vec3 s = o - a;
  const double u = s.dot(p) * inv;
  if (u < -kEdge || u > 1 + kEdge) return INFINITY;
  const Vec3 q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < -kEdge || u + v > 1 + kEdge) return INFINITY;
  return e2.dot(q) * inv;
}

}  // namespace

MeshQuery::Hit MeshQuery::ray(const Vec3& o, const Vec3& d, double t_min, double t_max) const {
  Hit best{t_max, -1};
  const Vec3 inv_d = d.cwiseInverse();  // +-inf where d[a] = 0: the slab test handles it
  int stack[128];
  int top = 0;
  if (slab_entry(o, inv_d, nodes_[0].lo, nodes_[0].hi, t_min, best.t) < INFINITY) stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (slab_entry(o, inv_d, n.lo, n.hi, t_min, best.t) == INFINITY) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const auto& f = mesh_.faces[order_[i]];
        const double t = ray_triangle(o, d, mesh_.vertices[f[0]], mesh_.vertices[f[1]], mesh_.vertices[f[2]]);
        if (t > t_min && t <= best.t && t < INFINITY) best = {t, order_[i]};
      }
      continue;
    }
    // Visit the child the ray enters first (pushed last).
    const double tl = slab_entry(o, inv_d, nodes_[n.left].lo, nodes_[n.left].hi, t_min, best.t);
    const double tr = slab_entry(o, inv_d, nodes_[n.right].lo, nodes_[n.right].hi, t_min, best.t);
    const int first = tl <= tr ? n.left : n.right, second = tl <= tr ? n.right : n.left;
    if (std::min(tl, tr) == INFINITY) continue;
    if (std::max(tl, tr) < INFINITY) stack[top++] = second;
    stack[top++] = first;
  }
  if (best.face < 0) best.t = INFINITY;
  return best;
}

double MeshQuery::winding_number(const Vec3& p, double beta) const {
  double w = 0;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    const Vec3 r = n.centre - p;
    const double d = r.norm();
    if (d > beta * n.radius && n.left >= 0) {
      // Dipole term: the cluster's area-weighted normal seen from p.
      w += n.normal_area.dot(r) / (d * d * d);
      continue;
    }
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const auto& f = mesh_.faces[order_[i]];
        w += solid_angle(p, mesh_.vertices[f[0]], mesh_.vertices[f[1]], mesh_.vertices[f[2]]);
      }
      continue;
    }
    stack[top++] = n.left;
    stack[top++] = n.right;
  }
  return w / (4.0 * M_PI);
}

double MeshQuery::signed_distance(const Vec3& p, Closest* c) const {
  const Closest cl = closest(p);
  if (c) *c = cl;
  return winding_number(p) > 0.5 ? -cl.dist : cl.dist;
}

Vec3 MeshQuery::face_normal(int f) const {
  if (f < 0 || f >= int(mesh_.faces.size())) return Vec3::Zero();
  const auto& t = mesh_.faces[f];
  const Vec3 n = (mesh_.vertices[t[1]] - mesh_.vertices[t[0]]).cross(mesh_.vertices[t[2]] - mesh_.vertices[t[0]]);
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : Vec3::Zero();
}

}  // namespace graspd
