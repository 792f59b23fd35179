// One point at a time: the lane traits of the kernels written over SIMD lanes
// (common/lanes_avx2.hpp has the four-lane version). A kernel template takes the traits
// L and uses L::V (a value per lane), L::M (a mask per lane) and these functions only.
#pragma once
#include <cmath>

namespace graspd {
namespace {  // internal to each unit, like Avx2Lanes

struct ScalarLanes {
  static constexpr int W = 1;  // lanes
  using V = double;
  using M = bool;
  static V set1(double x) { return x; }
  static V load(const double* p) { return *p; }
  static void store(double* p, V a) { *p = a; }
  static V sqrt(V a) { return std::sqrt(a); }
  static V sel(M m, V a, V b) { return m ? a : b; }  // m ? a : b per lane
  static M lt(V a, V b) { return a < b; }
  static M gt(V a, V b) { return a > b; }
  static M le(V a, V b) { return a <= b; }
  static M ge(V a, V b) { return a >= b; }
  static M nge(V a, V b) { return !(a >= b); }  // true for NaN
  static M ne(V a, V b) { return a != b; }
  static M both(M a, M b) { return a && b; }
  static bool none(M a) { return !a; }
  static double sum(V a) { return a; }  // sum over the lanes
  // (n x 3) arrays: the lanes' rows p[3 i + 0..2], as x, y, z
  static void load_rows3(const double* p, V& x, V& y, V& z) { x = p[0], y = p[1], z = p[2]; }
  static void store_rows3(double* p, V x, V y, V z) { p[0] = x, p[1] = y, p[2] = z; }
  static void zero_rows3(double* p) { p[0] = p[1] = p[2] = 0; }
  static M flag(const unsigned char* p, int bit) { return (*p & bit) != 0; }  // bit of the lane's byte
  static M flag_not_all(const unsigned char* p, int bits) { return (*p & bits) != bits; }  // some of bits clear
};

}  // namespace
}  // namespace graspd
