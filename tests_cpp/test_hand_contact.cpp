// The fused hand pipeline (adj_hand_contact) and self-collision (adj_hand_self_collision,
// adj_hand_self_collision_contacts) against central finite differences.
#include <algorithm>
#include <cstdio>

#include "check.hpp"
#include "common/rng.hpp"
#include "contact/contact.hpp"
#include "contact/hand_contact.hpp"
#include "kinematics/fk.hpp"
#include "contact_fixtures.hpp"

using namespace graspd;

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
      adj_link_point(p, gx, F[l], M[l]);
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

// Relative error of the contact-list adjoint (adj_hand_self_collision_contacts scaled by
// adj_energy, swept through FK) against central differences in base and joints of
// adj_energy * energy(poses), at the configuration x whose poses gave `contacts`.
template <typename Energy>
static double contact_list_adjoint_error(const HandModel& h, const std::vector<double>& x, const std::vector<Pose>& poses,
                                         const std::vector<SelfContact>& contacts, double k_n, double adj_energy,
                                         Energy energy) {
  const int nl = h.num_links();
  auto L = [&](const std::vector<double>& v) {
    std::vector<Pose> P(nl);
    fk_link_poses(h, v.data(), v.data() + 7, P.data());
    return adj_energy * energy(P.data());
  };
  std::vector<Vec3> F(nl, Vec3::Zero()), M(nl, Vec3::Zero());
  adj_hand_self_collision_contacts(contacts, k_n, adj_energy, F.data(), M.data());
  std::vector<double> an(7 + h.num_dofs(), 0.0);
  adj_fk_link_poses(h, x.data(), x.data() + 7, poses.data(), F.data(), M.data(), an.data(), an.data() + 7);
  return check::fd_relative_error(L, x, an, 1e-8);
}

// The contact-list form used by synthesis: adj_hand_self_collision_contacts, scaled by an
// arbitrary adj_energy and swept through FK, against central differences of the energy
// from hand_self_collision_contacts; the list holds exactly the penetrating points.
TEST(adj_hand_self_collision_contacts) {
  auto h = finger(600);
  const int nl = h->num_links();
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
    worst = std::max(worst, contact_list_adjoint_error(*h, x, poses, contacts, k_n, adj_energy, [&](const Pose* P) {
                       return hand_self_collision_contacts(*h, k_n, P, nullptr);
                     }));
  }
  std::printf("    adj_hand_self_collision_contacts: %d configurations, max relative error %.3g\n", tried, worst);
  CHECK(tried >= 3);
  CHECK(worst < 1e-5);
}

// Object points inside the links (object_in_hand_contacts): the energy equals its contact
// list's, the adjoint (adj_hand_self_collision_contacts with a = -1) swept through FK matches
// central differences of the energy in base and joints, and the margin is free depth.
TEST(adj_object_in_hand_contacts) {
  auto h = finger(300);
  const int nd = h->num_dofs(), nl = h->num_links();
  const double k_n = 1e3, adj_energy = 0.61;
  Rng rng(47);
  double worst = 0;
  int tried = 0;
  for (int trial = 0; trial < 40 && tried < 6; ++trial) {
    std::vector<double> x = {0.002 * rng.uniform(), -0.003 * rng.uniform(), 0.001, 0.05 * rng.uniform(), -0.04, 0.03, 1.0};
    for (int d = 0; d < nd; ++d) x.push_back(0.6 * (rng.uniform() - 0.5) * (d == nd - 1 ? 0.02 : 1.0));
    // A cloud of object points over the palm and the finger: many inside some link.
    std::vector<Vec3> pts;
    for (int i = 0; i < 400; ++i) pts.push_back(Vec3(0.0, 0.0, 0.03) + rand_vec(rng, 0.035));
    const ObjectPoints obj = make_object_points(pts, 0.0015 * rng.uniform());
    CHECK(obj.points.size() == pts.size());
    std::vector<Pose> poses(nl);
    fk_link_poses(*h, x.data(), x.data() + 7, poses.data());
    std::vector<SelfContact> contacts;
    const double e = object_in_hand_contacts(*h, k_n, obj, poses.data(), &contacts);
    if (contacts.size() < 5) continue;
    bool near_kink = false;
    double e_list = 0;
    for (const SelfContact& c : contacts) {
      CHECK(c.a == -1 && c.d < 0);
      near_kink |= c.d > -1e-6;
      e_list += 0.5 * (k_n * c.d) * (k_n * c.d);
    }
    if (near_kink) continue;
    ++tried;
    CHECK_NEAR(e_list, e, 1e-12 * e);
    worst = std::max(worst, contact_list_adjoint_error(*h, x, poses, contacts, k_n, adj_energy, [&](const Pose* P) {
                       return object_in_hand_contacts(*h, k_n, obj, P, nullptr);
                     }));
    // The margin is free depth: a margin beyond every point's depth leaves no contact.
    ObjectPoints deep = obj;
    deep.margin = 1.0;
    CHECK(object_in_hand_contacts(*h, k_n, deep, poses.data(), nullptr) == 0);
  }
  std::printf("    adj_object_in_hand_contacts: %d configurations, max relative error %.3g\n", tried, worst);
  CHECK(tried >= 3);
  CHECK(worst < 1e-5);
}

// The case the term exists for: an object part inside the palm box, which no hand point of
// the palm's surface sees (the points lie on the box's faces, outside the part). Its points
// inside the palm deeper than the margin give energy, none outside do, and the broad phase
// (chunk and link spheres) skips nothing the brute-force loop would find.
TEST(object_in_hand_finds_a_part_inside_a_link) {
  auto h = finger(300);
  std::vector<Pose> poses(h->num_links());
  const double base[7] = {0, 0, 0, 0, 0, 0, 1};
  const std::vector<double> q(h->num_dofs(), 0.0);
  fk_link_poses(*h, base, q.data(), poses.data());
  // The palm box spans z in [-0.02, 0]: a small cube of points at its centre, and points far away.
  std::vector<Vec3> pts;
  Rng rng(5);
  for (int i = 0; i < 200; ++i) pts.push_back(Vec3(0, 0, -0.01) + rand_vec(rng, 0.004));
  for (int i = 0; i < 200; ++i) pts.push_back(Vec3(0.3, 0.2, 0.1) + rand_vec(rng, 0.01));
  const ObjectPoints obj = make_object_points(pts, 0.003);
  std::vector<SelfContact> contacts;
  const double e = object_in_hand_contacts(*h, 1e3, obj, poses.data(), &contacts);
  CHECK(e > 0);
  CHECK(contacts.size() == 200);  // every point of the cube is >= 6 mm deep in the 20 mm thick palm
  for (const SelfContact& c : contacts) CHECK(c.b == 0 && c.x.norm() < 0.02);
  // Brute force over every link and point, no spheres.
  double brute = 0;
  for (int b = 0; b < h->num_links(); ++b) {
    if (!h->link_sdf[size_t(b)]) continue;
    for (const Vec3& x : obj.points) {
      Vec3 gr;
      const double d = sdf_eval(*h->link_sdf[size_t(b)], poses[size_t(b)].inverse().apply(x), gr, nullptr) + obj.margin;
      if (d < 0) brute += 0.5 * (1e3 * d) * (1e3 * d);
    }
  }
  CHECK_NEAR(brute, e, 1e-12 * e);
}

TEST_MAIN("hand_contact")
