// The named sets of initial object velocities the synthesis simulates (docs/method.md):
// the one table, read by the C ABI (graspd_disturbances, graspd_disturbance_name), the CLI
// and Python.
#pragma once
#include <string>
#include <vector>

namespace graspd {

// Names of the sets, in a fixed order ("axes" first: the default).
const std::vector<std::string>& disturbance_names();

// The set `name` as rows of (v_com [m/s], w [rad/s]), 6 doubles each, rest first.
// length [m]: the object's radius of gyration, used only by sets with spins
// ("axes+spin": |w| = |v| / length); must be finite and > 0 there. Throws
// GRASPD_ERR_INVALID_ARGUMENT for an unknown name (listing the known ones) or a bad length.
std::vector<double> disturbances(const std::string& name, double length);

}  // namespace graspd
