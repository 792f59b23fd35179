#include "synth/disturbances.hpp"

#include <cmath>

#include "common/error.hpp"

namespace graspd {

namespace {
// The paper's disturbance speed |0.01 (1, 1, 1)| [m/s].
const double kSpeed = 0.01 * std::sqrt(3.0);

void push(std::vector<double>& v, double a, double b, double c, double d, double e, double f) {
  v.insert(v.end(), {a, b, c, d, e, f});
}
}  // namespace

const std::vector<std::string>& disturbance_names() {
  static const std::vector<std::string> names = {"axes", "axes+spin", "paper", "diagonals"};
  return names;
}

std::vector<double> disturbances(const std::string& name, double length) {
  std::vector<double> v;
  push(v, 0, 0, 0, 0, 0, 0);  // at rest
  if (name == "paper") {  // +-0.01 (1, 1, 1) m/s
    for (double s : {1.0, -1.0}) push(v, 0.01 * s, 0.01 * s, 0.01 * s, 0, 0, 0);
  } else if (name == "axes" || name == "axes+spin") {  // the speed along +-x, +-y, +-z
    for (int a = 0; a < 3; ++a)
      for (double s : {1.0, -1.0}) {
        double u[6] = {0, 0, 0, 0, 0, 0};
        u[a] = s * kSpeed;
        v.insert(v.end(), u, u + 6);
      }
    if (name == "axes+spin") {  // spins of the same surface speed about +-x, +-y, +-z
      if (!(std::isfinite(length) && length > 0))
        fail(GRASPD_ERR_INVALID_ARGUMENT, "disturbances 'axes+spin' need the object's radius of gyration > 0, got ",
             length);
      const double w = kSpeed / length;
      for (int a = 0; a < 3; ++a)
        for (double s : {1.0, -1.0}) {
          double u[6] = {0, 0, 0, 0, 0, 0};
          u[3 + a] = s * w;
          v.insert(v.end(), u, u + 6);
        }
    }
  } else if (name == "diagonals") {  // 0.01 (+-1, +-1, +-1) m/s
    for (double x : {1.0, -1.0})
      for (double y : {1.0, -1.0})
        for (double z : {1.0, -1.0}) push(v, 0.01 * x, 0.01 * y, 0.01 * z, 0, 0, 0);
  } else {
    std::string known;
    for (const std::string& n : disturbance_names()) known += (known.empty() ? "" : ", ") + n;
    fail(GRASPD_ERR_INVALID_ARGUMENT, "unknown disturbances '", name, "' (known: ", known, ")");
  }
  return v;
}

}  // namespace graspd
