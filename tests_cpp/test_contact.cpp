// Contact forces (adj_contact_force), the fused hand pipeline (adj_hand_contact)
// and self-collision (adj_hand_self_collision) against central finite differences.
#include <algorithm>
#include <cstdio>

#include "check.hpp"
#include "common/error.hpp"
#include "common/rng.hpp"
#include "contact/contact_block.hpp"
#include "contact/euler_step.hpp"
#include "contact/grasp_metric.hpp"
#include "contact/hand_contact.hpp"
#include "mesh/mass_properties.hpp"
#include "kinematics/transform_points.hpp"
#include "sdf/grid_sample_block.hpp"

using namespace graspd;

static const SdfGrid& object_grid() {
  static const SdfGrid g = build_sdf(make_sphere(0.04, 3), 40, 0.01);
  return g;
}

static Vec3 rand_vec(Rng& rng, double s) {
  return Vec3((2 * rng.uniform() - 1) * s, (2 * rng.uniform() - 1) * s, (2 * rng.uniform() - 1) * s);
}

TEST(normal_force_and_friction_laws) {
  const SdfGrid& g = object_grid();
  ContactParams P;
  const Vec3 x(0, 0, 0.039);  // 1 mm inside the top of the sphere
  double d;
  const Vec3 f0 = contact_force(g, P, x, Vec3::Zero(), &d);
  CHECK(d < 0);
  CHECK_NEAR(f0.norm(), -P.k_n * d, 1e-9 * P.k_n);
  CHECK(f0.z() < 0);  // pushes the object away from the hand point (down, into the object)
  // Slow sliding: viscous regime f_t = -k_f v_t.
  const Vec3 slow(1e-8, 0, 0);
  const Vec3 ft_slow = contact_force(g, P, x, slow, nullptr) - f0;
  Vec3 gr;
  sdf_eval(g, x, gr, nullptr);
  const Vec3 n = gr.normalized();
  CHECK(((ft_slow + P.k_f * (slow - slow.dot(n) * n)).norm()) < 1e-9);
  // Fast sliding: Coulomb cap mu |f_n|.
  const Vec3 fast(0.5, 0, 0);
  const Vec3 ft_fast = contact_force(g, P, x, fast, nullptr) - f0;
  CHECK_NEAR(ft_fast.norm(), P.mu * f0.norm(), 1e-6 * f0.norm());
  CHECK(ft_fast.x() < 0);
  // Outside: no force at all.
  CHECK(contact_force(g, P, Vec3(0, 0, 0.06), fast, &d).norm() == 0 && d > 0);
  // The level-set offset r moves the surface outward.
  P.r = 0.03;
  CHECK(contact_force(g, P, Vec3(0, 0, 0.06), Vec3::Zero(), &d).norm() > 0 && d < 0);
}

// Exact gradient (alpha = 0) against finite differences, both friction regimes.
TEST(adj_contact_force) {
  const SdfGrid& g = object_grid();
  ContactParams P;
  P.alpha = 0;
  P.r = 0.002;
  Rng rng(21);
  double worst = 0;
  int tested = 0;
  for (int trial = 0; trial < 400 && tested < 200; ++trial) {
    const Vec3 x = Vec3(rand_vec(rng, 1.0)).normalized() * (0.04 + 0.004 * (rng.uniform() - 0.7));
    const Vec3 v = rand_vec(rng, trial % 2 ? 1e-6 : 0.3);  // viscous or Coulomb regime
    double d;
    contact_force(g, P, x, v, &d);
    if (d > -1e-5) continue;  // the kink of min(d, 0) is not smooth
    ++tested;
    const Vec3 w = rand_vec(rng, 1.0);
    Vec3 ax = Vec3::Zero(), av = Vec3::Zero();
    adj_contact_force(g, P, x, v, ax, &av, w);
    auto L = [&](const std::vector<double>& p) {
      return w.dot(contact_force(g, P, Vec3(p[0], p[1], p[2]), Vec3(p[3], p[4], p[5]), nullptr));
    };
    const double err = check::fd_relative_error(L, {x[0], x[1], x[2], v[0], v[1], v[2]},
                                                {ax[0], ax[1], ax[2], av[0], av[1], av[2]}, 1e-9);
    worst = std::max(worst, err);
  }
  std::printf("    adj_contact_force: %d points, max relative error %.3g\n", tested, worst);
  CHECK(tested >= 100);
  CHECK(worst < 1e-6);
}

// Leaky gradient: outside the surface the adjoint is alpha k_n (w . n) grad phi.
TEST(adj_contact_force_leak) {
  const SdfGrid& g = object_grid();
  ContactParams P;
  P.alpha = 0.25;
  const Vec3 x(0.0113, 0.0217, 0.0431);  // not on a cell face
  Vec3 gr;
  const double d = sdf_eval(g, x, gr, nullptr);
  CHECK(d > 0);
  const Vec3 w(0.3, -0.2, 0.9);
  Vec3 ax = Vec3::Zero(), av = Vec3::Zero();
  adj_contact_force(g, P, x, Vec3(0.1, 0, 0), ax, &av, w);
  // FD of phi gives grad phi independently.
  std::vector<double> fd(3);
  const double eps = 1e-7;
  for (int k = 0; k < 3; ++k) {
    Vec3 xp = x, xm = x;
    xp[k] += eps;
    xm[k] -= eps;
    Vec3 t;
    fd[k] = (sdf_eval(g, xp, t, nullptr) - sdf_eval(g, xm, t, nullptr)) / (2 * eps);
  }
  const Vec3 gfd(fd[0], fd[1], fd[2]);
  const Vec3 expect = P.alpha * P.k_n * w.dot(gfd.normalized()) * gfd;
  CHECK_MSG((ax - expect).norm() <= 1e-6 * expect.norm(), std::to_string(ax.norm()) + " vs " + std::to_string(expect.norm()) + " d " + std::to_string(d));
  CHECK(av.norm() == 0);
  P.alpha = 0;
  Vec3 ax0 = Vec3::Zero();
  adj_contact_force(g, P, x, Vec3(0.1, 0, 0), ax0, nullptr, w);
  CHECK(ax0.norm() == 0);
}

static const char* kFinger = R"(<robot name="finger">
  <link name="palm"><collision><origin xyz="0 0 -0.01"/><geometry><box size="0.06 0.06 0.02"/></geometry></collision></link>
  <link name="p1"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.015 0.015 0.04"/></geometry></collision></link>
  <link name="p2"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <link name="p3"><collision><origin xyz="0 0 0.01"/><geometry><sphere radius="0.009"/></geometry></collision></link>
  <link name="s"><collision><geometry><box size="0.01 0.03 0.01"/></geometry></collision></link>
  <joint name="a" type="revolute"><parent link="palm"/><child link="p1"/><origin xyz="0.02 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2"/></joint>
  <joint name="b" type="revolute"><parent link="p1"/><child link="p2"/><origin xyz="0 0 0.04"/><axis xyz="0 1 0"/><limit lower="-2" upper="2"/></joint>
  <joint name="c" type="revolute"><parent link="p2"/><child link="p3"/><origin xyz="0 0 0.03"/><axis xyz="0 1 0"/><limit lower="-2" upper="2"/>
    <mimic joint="b" multiplier="0.8"/></joint>
  <joint name="d" type="prismatic"><parent link="palm"/><child link="s"/><origin xyz="-0.02 0 0.01"/><axis xyz="1 0 0"/><limit lower="-0.01" upper="0.02"/></joint>
</robot>)";

static std::unique_ptr<HandModel> finger(int64_t n) {
  HandOptions o;
  o.n_points = n;
  o.link_sdf_resolution = 16;
  return build_hand(parse_urdf(kFinger, "finger.urdf"), "", o);
}

// Whether a configuration is a good finite-difference point: at least 5 points touch
// and none sits within 1e-6 m of the kink of min(d, 0).
static bool touches_away_from_kink(const HandModel& h, const SdfGrid& g, const ContactParams& P,
                                   const std::vector<double>& x, const double* twist) {
  std::vector<double> phi(h.num_points());
  HandWork w;
  hand_contact(h, g, P, x.data(), x.data() + 7, twist, nullptr, nullptr, phi.data(), w);
  int inside = 0;
  for (double p : phi) {
    inside += p < 0;
    if (std::abs(p) < 1e-6) return false;
  }
  return inside >= 5;
}

// Composition points -> forces -> wrench through FK: L = w_f . forces + w_w . wrench.
TEST(adj_hand_contact) {
  auto h = finger(400);
  const SdfGrid& g = object_grid();
  ContactParams P;
  P.alpha = 0;
  P.r = 0.004;
  const int nd = h->num_dofs(), np = h->num_points();
  Rng rng(31);
  double worst = 0;
  int tried = 0;
  HandWork w;
  for (int trial = 0; trial < 12; ++trial) {
    // Palm above the sphere, fingers curled over it: many points penetrate.
    std::vector<double> x = {0.005 * (rng.uniform() - 0.5), 0.005 * (rng.uniform() - 0.5), 0.052 + 0.004 * rng.uniform(),
                             0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5), 1.0};
    x[3] += 1.0;  // flip: fingers point down towards the object
    x[6] = 0.05;
    for (int d = 0; d < nd; ++d) x.push_back(0.5 * (rng.uniform() - 0.5));
    const double twist[6] = {0.02 * (rng.uniform() - 0.5), 0.02 * (rng.uniform() - 0.5), -0.01, 0.1, -0.2, 0.05};
    std::vector<double> wf(3 * np), ww(6);
    for (auto& v : wf) v = 2 * rng.uniform() - 1;
    for (auto& v : ww) v = 2 * rng.uniform() - 1;
    if (!touches_away_from_kink(*h, g, P, x, twist)) continue;
    ++tried;
    auto L = [&](const std::vector<double>& v) {
      std::vector<double> f(3 * np), wr(6);
      HandWork ww_;
      hand_contact(*h, g, P, v.data(), v.data() + 7, twist, f.data(), wr.data(), nullptr, ww_);
      double s = 0;
      for (int i = 0; i < 3 * np; ++i) s += wf[i] * f[i];
      for (int i = 0; i < 6; ++i) s += ww[i] * wr[i];
      return s;
    };
    std::vector<double> an(7 + nd, 0.0);
    adj_hand_contact(*h, g, P, x.data(), x.data() + 7, twist, an.data(), an.data() + 7, wf.data(), ww.data(), nullptr, w);
    const double err = check::fd_relative_error(L, x, an, 1e-9);
    worst = std::max(worst, err);
  }
  std::printf("    adj_hand_contact: %d configurations, max relative error %.3g\n", tried, worst);
  CHECK(tried >= 4);
  CHECK(worst < 1e-6);
}

// The blocked pipeline's short path for points that do not touch gives exactly what the
// per-point adjoint (adj_contact_force, leak included) gives, accumulated through FK.
TEST(adj_hand_contact_matches_per_point_adjoints) {
  auto h = finger(400);
  const SdfGrid& g = object_grid();
  ContactParams P;
  P.alpha = 0.3;
  P.r = 0.004;
  Rng rng(61);
  HandWork w;
  double worst = 0;
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> x = {0.002, -0.001, 0.055 + 0.003 * rng.uniform(), 1.0, 0.05, -0.03, 0.05};
    for (int d = 0; d < h->num_dofs(); ++d) x.push_back(0.5 * (rng.uniform() - 0.5));
    const double twist[6] = {0.01, -0.02, -0.01, 0.1, -0.2, 0.05};
    std::vector<double> wf(3 * h->num_points());
    for (auto& v : wf) v = 2 * rng.uniform() - 1;
    std::vector<double> phi(h->num_points());
    hand_contact(*h, g, P, x.data(), x.data() + 7, twist, nullptr, nullptr, phi.data(), w);
    const int touching = int(std::count_if(phi.begin(), phi.end(), [](double p) { return p < 0; }));
    CHECK(touching > 0 && touching < h->num_points());  // both paths are exercised
    std::vector<double> fast(7 + h->num_dofs(), 0.0), ref(7 + h->num_dofs(), 0.0);
    adj_hand_contact(*h, g, P, x.data(), x.data() + 7, twist, fast.data(), fast.data() + 7, wf.data(), nullptr, nullptr, w);
    std::vector<Pose> poses(h->num_links());
    fk_link_poses(*h, x.data(), x.data() + 7, poses.data());
    std::vector<Vec3> F(h->num_links(), Vec3::Zero()), M(h->num_links(), Vec3::Zero());
    const Vec3 v0(twist[0], twist[1], twist[2]), om(twist[3], twist[4], twist[5]);
    for (int i = 0; i < h->num_points(); ++i) {
      const int l = h->point_link[i];
      const Vec3 p = poses[l].apply(h->point_local[i]);
      Vec3 gx = Vec3::Zero(), gv = Vec3::Zero();
      adj_contact_force(g, P, p, v0 + om.cross(p), gx, &gv, load3(wf.data() + 3 * i));
      gx += gv.cross(om);
      accumulate_point_adjoint(p, gx, F[l], M[l]);
    }
    adj_fk_link_poses(*h, x.data(), x.data() + 7, poses.data(), F.data(), M.data(), ref.data(), ref.data() + 7);
    double scale = 1e-12, diff = 0;
    for (size_t k = 0; k < ref.size(); ++k) {
      scale = std::max(scale, std::abs(ref[k]));
      diff = std::max(diff, std::abs(ref[k] - fast[k]));
    }
    worst = std::max(worst, diff / scale);
  }
  std::printf("    blocked vs per-point adjoint (leaky): max relative difference %.2e\n", worst);
  CHECK(worst < 1e-12);
}

// The contact kernels (contact_block: forces and their adjoint) in AVX2 lanes and in one
// lane, against each other and against the per-point functions of contact.hpp on the same
// samples. Two blocks: (a) points touching (sticking and sliding) and leaking, some beyond
// the grid, alpha > 0, every input and output given; (b) points touching beyond the grid
// (the Hessian's outside terms), lanes without a gradient, alpha = 0, no force adjoint and
// no outputs but the sums, and a tail of fewer than four.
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

TEST(adj_hand_self_collision) {
  auto h = finger(600);
  CHECK(!h->collision_pairs.empty());
  const int nd = h->num_dofs();
  const double k_n = 1e3;
  Rng rng(41);
  double worst = 0;
  int tried = 0;
  HandWork w;
  for (int trial = 0; trial < 40 && tried < 6; ++trial) {
    std::vector<double> x = {0.1, -0.2, 0.3, 0.2, 0.1, -0.3, 0.9};
    // Fold the finger back onto the palm and the slider so links interpenetrate.
    x.push_back(-1.2 - 0.8 * rng.uniform());
    x.push_back(-1.0 - rng.uniform());
    x.push_back(0.02 * rng.uniform());
    const double e = hand_self_collision(*h, k_n, x.data(), x.data() + 7, w);
    if (e <= 0) continue;
    ++tried;
    auto L = [&](const std::vector<double>& v) {
      HandWork ww;
      return hand_self_collision(*h, k_n, v.data(), v.data() + 7, ww);
    };
    std::vector<double> an(7 + nd, 0.0);
    adj_hand_self_collision(*h, k_n, x.data(), x.data() + 7, an.data(), an.data() + 7, 1.0, w);
    worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-8));
  }
  std::printf("    adj_hand_self_collision: %d configurations, max relative error %.3g\n", tried, worst);
  CHECK(tried >= 3);
  CHECK(worst < 1e-5);
  // The rest pose (straight finger) does not collide.
  std::vector<double> rest = {0, 0, 0, 0, 0, 0, 1, 0, 0, 0};
  CHECK(hand_self_collision(*h, k_n, rest.data(), rest.data() + 7, w) == 0);
}

// The contact-list form used by synthesis: adj_self_collision_contacts, scaled by an
// arbitrary adj_energy and swept through FK, against central differences of the energy
// from hand_self_collision_contacts; the list holds exactly the penetrating points.
TEST(adj_self_collision_contacts) {
  auto h = finger(600);
  const int nd = h->num_dofs(), nl = h->num_links();
  const double k_n = 1e3, adj_energy = 0.37;
  Rng rng(43);
  double worst = 0;
  int tried = 0;
  for (int trial = 0; trial < 40 && tried < 6; ++trial) {
    std::vector<double> x = {-0.1, 0.2, 0.05, -0.1, 0.3, 0.2, 0.8};
    x.push_back(-1.2 - 0.8 * rng.uniform());
    x.push_back(-1.0 - rng.uniform());
    x.push_back(0.02 * rng.uniform());
    std::vector<Pose> poses(nl);
    fk_link_poses(*h, x.data(), x.data() + 7, poses.data());
    std::vector<SelfContact> contacts;
    const double e = hand_self_collision_contacts(*h, k_n, poses.data(), &contacts);
    if (e <= 0) continue;
    ++tried;
    double e_list = 0;
    for (const SelfContact& c : contacts) {
      CHECK(c.d < 0);
      e_list += 0.5 * (k_n * c.d) * (k_n * c.d);
    }
    CHECK_NEAR(e_list, e, 1e-12 * e);
    auto L = [&](const std::vector<double>& v) {
      std::vector<Pose> P(nl);
      fk_link_poses(*h, v.data(), v.data() + 7, P.data());
      return adj_energy * hand_self_collision_contacts(*h, k_n, P.data(), nullptr);
    };
    std::vector<Vec3> F(nl, Vec3::Zero()), M(nl, Vec3::Zero());
    adj_self_collision_contacts(contacts, k_n, adj_energy, F.data(), M.data());
    std::vector<double> an(7 + nd, 0.0);
    adj_fk_link_poses(*h, x.data(), x.data() + 7, poses.data(), F.data(), M.data(), an.data(), an.data() + 7);
    worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-8));
  }
  std::printf("    adj_self_collision_contacts: %d configurations, max relative error %.3g\n", tried, worst);
  CHECK(tried >= 3);
  CHECK(worst < 1e-5);
}

TEST(mass_properties_of_a_box) {
  TriMesh box = make_box(Vec3(0.06, 0.04, 0.02));
  const Mat3 R = rpy_to_matrix(0.3, -0.5, 1.2);
  box.transform(Pose{R, Vec3(0.1, -0.2, 0.05)});
  const MassProperties mp = mass_properties(box, 1000.0);
  const double m = 1000.0 * 0.06 * 0.04 * 0.02;
  CHECK_NEAR(mp.volume, 0.06 * 0.04 * 0.02, 1e-15);
  CHECK_NEAR(mp.mass, m, 1e-12);
  CHECK((mp.com - Vec3(0.1, -0.2, 0.05)).norm() < 1e-14);
  Mat3 I0 = Mat3::Zero();  // box axes
  I0(0, 0) = m / 12 * (0.04 * 0.04 + 0.02 * 0.02);
  I0(1, 1) = m / 12 * (0.06 * 0.06 + 0.02 * 0.02);
  I0(2, 2) = m / 12 * (0.06 * 0.06 + 0.04 * 0.04);
  CHECK((mp.inertia - R * I0 * R.transpose()).norm() < 1e-12 * I0.norm() + 1e-15);
  TriMesh inward = make_box(Vec3(0.1, 0.1, 0.1));
  for (auto& f : inward.faces) std::swap(f[1], f[2]);
  bool threw = false;
  try {
    mass_properties(inward, 1000.0);
  } catch (const Error& e) {
    threw = e.status() == GRASPD_ERR_INVALID_MESH;
  }
  CHECK(threw);
}

// adj_grasp_metric (through adj_hand_contact) against finite differences, alpha = 0.
// The object's Euler step and speed (contact/euler_step.hpp): adjoints against central
// differences of L = speed(step(F, T)) + a . v1 + b . w1 at random inputs, and the LDLT solve
// against the explicit inverse.
TEST(adj_euler_step) {
  Rng rng(123);
  double worst = 0, worst_inv = 0;
  for (int trial = 0; trial < 20; ++trial) {
    auto r3 = [&](double s) { return Vec3(s * (rng.uniform() - 0.5), s * (rng.uniform() - 0.5), s * (rng.uniform() - 0.5)); };
    Mat3 Q = Eigen::Quaterniond(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5)
                 .normalized()
                 .toRotationMatrix();
    const Vec3 d(1e-4 * (1 + rng.uniform()), 2e-4 * (1 + rng.uniform()), 3e-4 * (1 + rng.uniform()));
    const Mat3 inertia = Q * d.asDiagonal() * Q.transpose();  // [kg m^2], SPD
    const InertiaSolver I(inertia);
    const double dt = 1e-3 * (1 + rng.uniform()), mass = 0.1 + rng.uniform(), length = 0.02 + 0.05 * rng.uniform();
    const Vec3 g = r3(20), v = r3(0.1), w = r3(2), a = r3(1), b = r3(1);
    auto L = [&](const std::vector<double>& x) {
      const EulerStep s = euler_step(dt, mass, g, I, v, w, Vec3(x[0], x[1], x[2]), Vec3(x[3], x[4], x[5]));
      return object_speed(length, s) + a.dot(s.v1) + b.dot(s.w1);
    };
    const std::vector<double> x = {10 * (rng.uniform() - 0.5), 10 * (rng.uniform() - 0.5), 10 * (rng.uniform() - 0.5),
                                   0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5)};
    const Vec3 F(x[0], x[1], x[2]), T(x[3], x[4], x[5]);
    const EulerStep s = euler_step(dt, mass, g, I, v, w, F, T);
    const double speed = object_speed(length, s);
    Vec3 av1 = a, aw1 = b, aF = Vec3::Zero(), aT = Vec3::Zero();
    adj_object_speed(length, s, speed, 1.0, av1, aw1);
    adj_euler_step(dt, mass, I, av1, aw1, aF, aT);
    const std::vector<double> an = {aF.x(), aF.y(), aF.z(), aT.x(), aT.y(), aT.z()};
    worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-6));
    const Vec3 w1_inv = w + dt * (inertia.inverse() * T);
    worst_inv = std::max(worst_inv, (s.w1 - w1_inv).norm() / s.w1.norm());
  }
  std::printf("    adj_euler_step + adj_object_speed: max relative error %.3g; LDLT vs inverse %.3g\n", worst,
              worst_inv);
  CHECK(worst < 1e-7);
  CHECK(worst_inv < 1e-13);
  // At rest the norm has no gradient: nothing accumulates.
  const EulerStep rest{Vec3::Zero(), Vec3::Zero()};
  Vec3 av = Vec3::Zero(), aw = Vec3::Zero();
  adj_object_speed(0.05, rest, object_speed(0.05, rest), 1.0, av, aw);
  CHECK(av.isZero(0) && aw.isZero(0));
}

TEST(adj_grasp_metric) {
  auto h = finger(400);
  const SdfGrid& g = object_grid();
  ContactParams P;
  P.alpha = 0;
  P.r = 0.004;
  SimParams S;
  const MassProperties mp = mass_properties(make_sphere(0.04, 3), 400.0);
  S.mass = mp.mass;
  S.com = mp.com;
  S.inertia = mp.inertia;
  S.gravity = Vec3(0, 0, -9.8);
  S.initial = {0, 0, 0, 0, 0, 0, 0.01, 0.01, 0.01, 0, 0, 0, -0.01, -0.01, -0.01, 0.3, -0.2, 0.1};
  const int nd = h->num_dofs();
  Rng rng(51);
  HandWork w;
  double worst = 0;
  int tried = 0;
  for (int trial = 0; trial < 12 && tried < 5; ++trial) {
    std::vector<double> x = {0.005 * (rng.uniform() - 0.5), 0.005 * (rng.uniform() - 0.5), 0.052 + 0.004 * rng.uniform(),
                             1.0 + 0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5), 0.05};
    for (int d = 0; d < nd; ++d) x.push_back(0.5 * (rng.uniform() - 0.5));
    if (!touches_away_from_kink(*h, g, P, x, nullptr)) continue;
    ++tried;
    auto L = [&](const std::vector<double>& v) {
      HandWork ww;
      return grasp_metric(*h, g, P, S, v.data(), v.data() + 7, nullptr, ww);
    };
    std::vector<double> an(7 + nd, 0.0);
    adj_grasp_metric(*h, g, P, S, x.data(), x.data() + 7, an.data(), an.data() + 7, 1.0, w);
    worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-9));
  }
  std::printf("    adj_grasp_metric: %d configurations, max relative error %.3g\n", tried, worst);
  CHECK(tried >= 3);
  CHECK(worst < 1e-6);
}

TEST_MAIN("contact")
