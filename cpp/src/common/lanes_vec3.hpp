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

// H gg at lane group i, H the Hessian of phi as sdf_hessian gives it, from a block's sample
// fields p.txy, p.txz, p.tyz, p.ex, p.ey, p.ez, p.dist, p.in (SdfBlockHessian): the mixed
// terms of the cell interpolant on in-grid axes, plus (I - e e^T / |e|^2) / |e| on the
// clamped ones (e and dist are read only where a lane is outside, as SdfBlockHessian allows).
template <class L, class P>
inline V3<typename L::V> sdf_hessian_times(const P& p, int i, const V3<typename L::V>& gg) {
  using V = typename L::V;
  using M = typename L::M;
  const V zero = L::set1(0.0);
  const M i0 = L::flag(p.in + i, 1), i1 = L::flag(p.in + i, 2), i2 = L::flag(p.in + i, 4);
  const V hxy = L::sel(L::both(i0, i1), L::load(p.txy + i), zero);
  const V hxz = L::sel(L::both(i0, i2), L::load(p.txz + i), zero);
  const V hyz = L::sel(L::both(i1, i2), L::load(p.tyz + i), zero);
  V3<V> Hg{hxy * gg.y + hxz * gg.z, hxy * gg.x + hyz * gg.z, hxz * gg.x + hyz * gg.y};
  const M outside = L::flag_not_all(p.in + i, 7);
  if (!L::none(outside)) {
    const V dist = L::sel(outside, L::load(p.dist + i), zero);
    const V inv = L::sel(L::gt(dist, zero), L::set1(1.0) / dist, zero), inv3 = inv * inv * inv;
    const V3<V> e{L::sel(i0, zero, L::load(p.ex + i)), L::sel(i1, zero, L::load(p.ey + i)),
                  L::sel(i2, zero, L::load(p.ez + i))};  // 0 on in-grid axes (unread there)
    const V eg = dot(e, gg) * inv3;
    Hg = Hg + V3<V>{L::sel(i0, zero, inv * gg.x) - e.x * eg, L::sel(i1, zero, inv * gg.y) - e.y * eg,
                    L::sel(i2, zero, inv * gg.z) - e.z * eg};
  }
  return Hg;
}

}  // namespace
}  // namespace graspd
