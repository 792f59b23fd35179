// Triangle meshes: the in-memory form, loading (assimp), primitives and checks.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/math.hpp"

namespace graspd {

struct TriMesh {
  std::vector<Vec3> vertices;                 // (nv) [m]
  std::vector<Eigen::Vector3i> faces;         // (nf) vertex indices, counter-clockwise outward
  void append(const TriMesh& other, const Pose& T = Pose{});
  void transform(const Pose& T);
  double area() const;
  void bounds(Vec3& lo, Vec3& hi) const;
};

// Reads any format assimp knows (STL, OBJ, PLY, DAE, ...); node transforms are baked
// in; Collada up-axis is ignored (ROS convention); vertices are multiplied by scale.
TriMesh load_mesh(const std::string& path, const Vec3& scale = Vec3::Ones());

// Builds a mesh from raw arrays, checking indices and finiteness.
TriMesh mesh_from_arrays(const double* vertices, int64_t nv, const int32_t* faces, int64_t nf);

// Throws GRASPD_ERR_INVALID_MESH when the mesh has no faces, a non-finite vertex, an
// index out of range, or zero total area / zero extent. `what` names it in messages.
void validate_mesh(const TriMesh& m, const std::string& what);

TriMesh make_box(const Vec3& size);
TriMesh make_cylinder(double radius, double length, int segments = 32);  // axis z
TriMesh make_sphere(double radius, int subdivisions = 3);                // icosphere

}  // namespace graspd
