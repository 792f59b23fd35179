// Exact queries against a triangle mesh, for evaluation: closest point (AABB tree),
// generalised winding number (Barill et al. 2018: exact solid angles near the
// point, a dipole expansion for far clusters) and the signed distance that
// combines them (negative where the winding number exceeds 1/2).
#pragma once
#include <vector>

#include "mesh/mesh.hpp"

namespace graspd {

class MeshQuery {
 public:
  explicit MeshQuery(TriMesh mesh);  // validates; builds the tree

  struct Closest {
    double dist;   // unsigned distance [m]
    Vec3 point;    // closest point on the surface
    int face;      // its triangle
  };
  Closest closest(const Vec3& p) const;
  struct Hit {
    double t;  // ray parameter of the hit: the point is o + t d
    int face;  // its triangle
  };
  // The first triangle the ray o + t d meets with t in (t_min, t_max] (any side, any
  // winding); face -1 and t = INFINITY when none. Exact up to rounding (Moller-Trumbore per
  // triangle with 1e-12 of slack at its edges, the tree's boxes culled by the slab test);
  // zero-area triangles are never hit.
  Hit ray(const Vec3& o, const Vec3& d, double t_min, double t_max) const;
  // Winding number: ~1 inside a closed, outward-wound surface, ~0 outside; holes
  // give values in between. beta: far-field acceptance (distance / cluster radius).
  double winding_number(const Vec3& p, double beta = 4.0) const;
  // Signed distance: -dist where winding_number > 0.5.
  double signed_distance(const Vec3& p, Closest* c = nullptr) const;
  Vec3 face_normal(int f) const;  // unit, from the winding order
  const TriMesh& mesh() const { return mesh_; }

 private:
  struct Node {
    Vec3 lo, hi;           // bounds
    Vec3 centre;           // area-weighted centroid
    Vec3 normal_area;      // sum of area-weighted normals (dipole moment)
    double radius;         // max distance from centre to a vertex in the node
    int left = -1, right = -1;  // children, -1 for leaves
    int begin = 0, end = 0;     // leaf range into order_
  };
  int build(int begin, int end);
  TriMesh mesh_;
  std::vector<Node> nodes_;
  std::vector<int> order_;  // face indices, leaves hold contiguous ranges
};

}  // namespace graspd
