// Closest point on a triangle (Ericson, Real-Time Collision Detection, 5.1.5),
// written for our types. Returns the squared distance.
#pragma once
#include "common/math.hpp"

namespace graspd {

inline double closest_point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                                     Vec3* closest = nullptr) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  Vec3 q;
  if (d1 <= 0 && d2 <= 0) {
    q = a;
  } else {
    const Vec3 bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) {
      q = b;
    } else {
      const double vc = d1 * d4 - d3 * d2;
      if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        q = a + (d1 / (d1 - d3)) * ab;
      } else {
        const Vec3 cp = p - c;
        const double d5 = ab.dot(cp), d6 = ac.dot(cp);
        if (d6 >= 0 && d5 <= d6) {
          q = c;
        } else {
          const double vb = d5 * d2 - d1 * d6;
          if (vb <= 0 && d2 >= 0 && d6 <= 0) {
            q = a + (d2 / (d2 - d6)) * ac;
          } else {
            const double va = d3 * d6 - d5 * d4;
            if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
              q = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
            } else {
              const double denom = va + vb + vc;
              if (!(std::abs(denom) > 0)) {  // degenerate triangle: nearest vertex
                q = a;
                if ((p - b).squaredNorm() < (p - q).squaredNorm()) q = b;
                if ((p - c).squaredNorm() < (p - q).squaredNorm()) q = c;
              } else {
                const double v = vb / denom, w = vc / denom;
                q = a + ab * v + ac * w;
              }
            }
          }
        }
      }
    }
  }
  if (closest) *closest = q;
  return (p - q).squaredNorm();
}

}  // namespace graspd
