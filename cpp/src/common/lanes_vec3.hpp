// Three-vectors of lane values (V3<L::V>) and their arithmetic, for the kernels written
// over lane traits (common/lanes_scalar.hpp, common/lanes_avx2.hpp). Templates only, in an
// anonymous namespace like the traits: each unit gets its own copy, built for its target.
#pragma once

namespace graspd {
namespace {

template <class V>
struct V3 {
  V x, y, z;
};
template <class V>
inline V3<V> operator+(const V3<V>& a, const V3<V>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class V>
inline V3<V> operator-(const V3<V>& a, const V3<V>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class V>
inline V3<V> scale(const V& s, const V3<V>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class V>
inline V dot(const V3<V>& a, const V3<V>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class V>
inline V3<V> cross(const V3<V>& a, const V3<V>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class V>
inline V3<V> add_cross(const V3<V>& a, const V3<V>& b, const V3<V>& c) {  // a + b x c, in fused steps
  return {a.x + b.y * c.z - b.z * c.y, a.y + b.z * c.x - b.x * c.z, a.z + b.x * c.y - b.y * c.x};
}
template <class L>
inline V3<typename L::V> sel3(typename L::M m, const V3<typename L::V>& a, const V3<typename L::V>& b) {
  return {L::sel(m, a.x, b.x), L::sel(m, a.y, b.y), L::sel(m, a.z, b.z)};
}
template <class L>
inline V3<typename L::V> bcast3(const double* p) {
  return {L::set1(p[0]), L::set1(p[1]), L::set1(p[2])};
}
template <class L>
inline V3<typename L::V> load3(const double* x, const double* y, const double* z, int i) {
  return {L::load(x + i), L::load(y + i), L::load(z + i)};
}
template <class L>
inline void sum3(const V3<typename L::V>& a, double* out) {
  out[0] = L::sum(a.x);
  out[1] = L::sum(a.y);
  out[2] = L::sum(a.z);
}

}  // namespace
}  // namespace graspd
