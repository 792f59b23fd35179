// Mass, centre of mass and inertia of a closed triangle mesh of uniform density, by the
// divergence theorem over signed tetrahedra (Eberly, "Polyhedral Mass Properties").
#pragma once
#include "mesh/mesh.hpp"

namespace graspd {

struct MassProperties {
  double volume = 0;            // [m^3]
  double mass = 0;              // [kg]
  Vec3 com = Vec3::Zero();      // [m], mesh frame
  Mat3 inertia = Mat3::Zero();  // [kg m^2] about the centre of mass, mesh axes
};

// Throws GRASPD_ERR_INVALID_MESH when the enclosed volume is not positive (open or
// inward-wound mesh).
MassProperties mass_properties(const TriMesh& m, double density);

// The dynamics of a uniform solid object of total `mass` [kg] (> 0, finite): the mesh's mass
// properties scaled to that mass, or, where the mesh is empty or mass_properties refuses it
// (GRASPD_ERR_INVALID_MESH: open, inward-wound, flat), a solid box of the bounds [lo, hi] [m]
// with its centre as the centre of mass (used_box). length [m] is the radius of gyration,
// sqrt(trace(inertia) / (2 mass)). The C ABI's graspd_sim_params_of_object.
struct ObjectDynamics {
  double mass = 0;              // [kg]
  Vec3 com = Vec3::Zero();      // [m], mesh frame
  Mat3 inertia = Mat3::Zero();  // [kg m^2] about com, mesh axes
  double length = 0;            // [m] radius of gyration
  bool used_box = false;        // the bounds' box stood in for the mesh
};
ObjectDynamics object_dynamics(const TriMesh& m, const Vec3& lo, const Vec3& hi, double mass);

}  // namespace graspd
