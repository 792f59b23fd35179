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

}  // namespace graspd
