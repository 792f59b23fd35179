// The contact kernels (contact_block.hpp) in AVX2 lanes and in one lane, against each other
// and against the per-point functions of contact.hpp.
#include <algorithm>
#include <cstdio>

#include "check.hpp"
#include "common/rng.hpp"
#include "contact/contact.hpp"
#include "contact/contact_block.hpp"
#include "kinematics/transform_points.hpp"
#include "sdf/grid_sample_block.hpp"
#include "contact_fixtures.hpp"

using namespace graspd;

// The contact kernels (contact_block: forces and their adjoint) in AVX2 lanes and in one
// lane, against each other and against the per-point functions of contact.hpp on the same
// samples. Two blocks: (a) points touching (sticking and sliding) and leaking, some beyond
// the grid, alpha > 0, every input and output given; (b) points touching beyond the grid
// (the Hessian's outside terms), lanes without a gradient, alpha = 0, no force adjoint and
// no outputs but the sums, and a tail of fewer than four. Simd::kAuto runs
// adj_contact_block_avx2 (where the CPU has AVX2) and kScalar adj_contact_block_lanes in one
// lane; both scatter through adj_scatter_point_force. The per-point functions they are
// compared with are checked against finite differences in test_contact.cpp.
TEST(contact_block_lanes_match_per_point) {
  const SdfGrid& g = object_grid();
  Rng rng(71);
  Pose T;  // a small rotation about z and a shift
  const double c = std::cos(0.1), s = std::sin(0.1);
  T.R << c, -s, 0, s, c, 0, 0, 0, 1;
  T.p = Vec3(0.001, -0.002, 0.0005);
  const double twist[6] = {2e-6, -1e-6, 3e-6, 4e-4, -2e-4, 1e-4};  // slow: some points stick, some slide
  double worst = 0;
  for (int blk = 0; blk < 2; ++blk) {
    const bool full = blk == 0;
    ContactParams P;
    P.alpha = full ? 0.2 : 0.0;
    P.r = full ? 0.003 : 0.02;
    const int n = full ? 63 : 37;
    std::vector<double> lx(n), ly(n), lz(n), x(n), y(n), z(n), phi(n), gx(n), gy(n), gz(n), adj(3 * n);
    std::vector<double> txy(n), txz(n), tyz(n), ex(n), ey(n), ez(n), dist(n);
    std::vector<unsigned char> in(n);
    for (int i = 0; i < n; ++i) {
      // (a): a shell around the sphere's surface (radius 0.04), every fifth point far beyond the
      // grid (half-width 0.05); (b): a thicker shell, every third point just beyond a face
      Vec3 dir = rand_vec(rng, 1).normalized();
      double rad = full ? 0.035 + 0.012 * rng.uniform() : 0.03 + 0.045 * rng.uniform();
      if (full && i % 5 == 0) rad = 0.06 + 0.03 * rng.uniform();
      if (!full && i % 3 == 0) dir = Vec3::Unit(i % 2 ? 0 : 2) * (i % 4 ? 1 : -1), rad = 0.052 + 0.006 * rng.uniform();
      const Vec3 l = T.inverse().apply(rad * dir);
      lx[i] = l.x(), ly[i] = l.y(), lz[i] = l.z();
    }
    for (auto& a : adj) a = 2 * rng.uniform() - 1;
    transform_points(T, n, lx.data(), ly.data(), lz.data(), x.data(), y.data(), z.data());
    SdfBlockHessian H;
    H.txy = txy.data(), H.txz = txz.data(), H.tyz = tyz.data(), H.ex = ex.data(), H.ey = ey.data();
    H.ez = ez.data(), H.dist = dist.data(), H.in = in.data();
    sdf_sample_block(g, n, x.data(), y.data(), z.data(), phi.data(), gx.data(), gy.data(), gz.data(), &H);
    if (!full)
      for (int i = 1; i < n; i += 9) gx[i] = gy[i] = gz[i] = 0;  // no gradient: no force, no leak
    const ContactPoints pts{n, x.data(), y.data(), z.data(), phi.data(), gx.data(), gy.data(), gz.data(),
                            txy.data(), txz.data(), tyz.data(), ex.data(), ey.data(), ez.data(), dist.data(), in.data()};
    ContactConsts cc{};
    cc.r = P.r, cc.k_n = P.k_n, cc.k_f = P.k_f, cc.mu = P.mu, cc.leak = P.alpha * P.k_n;
    for (int k = 0; k < 3; ++k) cc.v0[k] = twist[k], cc.om[k] = twist[3 + k], cc.aF[k] = 0.3 * (k + 1), cc.aT[k] = -0.2 * k;
    // The per-point reference, on the block's samples.
    const Vec3 v0(twist[0], twist[1], twist[2]), om(twist[3], twist[4], twist[5]);
    const Vec3 aF(cc.aF[0], cc.aF[1], cc.aF[2]), aT(cc.aT[0], cc.aT[1], cc.aT[2]);
    Vec3 F = Vec3::Zero(), M = Vec3::Zero(), gF = Vec3::Zero(), gM = Vec3::Zero();
    std::vector<double> f_ref(3 * n), d_ref(n);
    int touching = 0, sticking = 0, touching_outside = 0, outside = 0;
    for (int i = 0; i < n; ++i) {
      const Vec3 p(x[i], y[i], z[i]), v = v0 + om.cross(p);
      const SdfSample smp = H.sample(i, phi[i], Vec3(gx[i], gy[i], gz[i]));
      Vec3 ga = Vec3::Zero(), gv = Vec3::Zero();
      const Vec3 gf = (full ? load3(adj.data() + 3 * i) : Vec3::Zero()) + aF + aT.cross(p);
      const Vec3 f = adj_contact_force_at(smp, P, v, ga, &gv, gf, &d_ref[i]);
      store3(f_ref.data() + 3 * i, f);
      ga += f.cross(aT) + gv.cross(om);
      F += f, M += p.cross(f), gF += ga, gM += p.cross(ga);
      const bool out = in[i] != 7;
      outside += out;
      if (f.norm() > 0) {
        ++touching;
        touching_outside += out;
        const Vec3 nn = smp.grad.normalized(), vt = v - v.dot(nn) * nn;
        sticking += P.k_f * vt.norm() <= -P.mu * P.k_n * d_ref[i];
      }
    }
    std::printf("    block %c of %d: %d touching (%d sticking, %d outside the grid), %d outside the grid\n",
                full ? 'a' : 'b', n, touching, sticking, touching_outside, outside);
    CHECK(touching > 4 && sticking > 0 && sticking < touching && outside > 4 && touching < n - 4);
    if (!full) CHECK(touching_outside > 4);
    auto rel = [](const double* a, const Vec3& b) {
      return (Vec3(a[0], a[1], a[2]) - b).norm() / std::max(b.norm(), 1e-300);
    };
    for (int lanes = 0; lanes < 2; ++lanes) {
      std::vector<double> forces(3 * n, NAN), phio(n, NAN), forces_adj(3 * n, NAN);
      double Fo[3] = {0, 0, 0}, Mo[3] = {0, 0, 0}, aFo[3] = {0, 0, 0}, aMo[3] = {0, 0, 0};
      const Simd simd = lanes == 1 ? Simd::kAuto : Simd::kScalar;
      contact_block(cc, pts, full ? forces.data() : nullptr, full ? phio.data() : nullptr, Fo, Mo, simd);
      adj_contact_block(cc, pts, full ? adj.data() : nullptr, full ? forces_adj.data() : nullptr, aFo, aMo, simd);
      worst = std::max({worst, rel(Fo, F), rel(Mo, M), rel(aFo, gF), rel(aMo, gM)});
      if (full)
        for (int i = 0; i < n; ++i) {  // every output written, as the reference
          const Vec3 fr = load3(f_ref.data() + 3 * i);
          const double scale = std::max(fr.norm(), 1e-9);
          worst = std::max({worst, (load3(forces.data() + 3 * i) - fr).norm() / scale,
                            (load3(forces_adj.data() + 3 * i) - fr).norm() / scale,
                            std::abs(phio[i] - d_ref[i]) / std::max(std::abs(d_ref[i]), 1e-9)});
        }
    }
  }
  std::printf("    contact_block (%s and one lane) vs per point: max relative difference %.2e\n",
              contact_block_uses_avx2() ? "AVX2" : "no AVX2 here", worst);
  CHECK(worst < 1e-12);
}

TEST_MAIN("contact_block")
