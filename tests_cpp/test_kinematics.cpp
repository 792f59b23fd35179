// URDF parsing, hand building and forward kinematics; adj_fk_link_poses through
// link poses, contact points and normals against central finite differences.
#include <cstdio>
#include <cstring>

#include "check.hpp"
#include "test_hands.hpp"
#include "common/error.hpp"
#include "common/rng.hpp"
#include "kinematics/fk.hpp"
#include "kinematics/transform_points.hpp"

using namespace graspd;

static std::unique_ptr<HandModel> load(const char* xml, const std::string& base = "", int64_t n = 300) {
  HandOptions o;
  o.base_link = base;
  o.n_points = n;
  return build_hand(parse_urdf(xml, "test.urdf"), "", o);
}

static std::vector<double> random_base(Rng& rng) {
  return {rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5,
          2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1};
}

TEST(structure) {
  auto h = load(kHand);
  CHECK(h->num_links() == 8);
  CHECK(h->link_names[0] == "world_mount");
  CHECK(h->num_dofs() == 3);  // j1, j2, slide; mj1 and mj2 are mimic
  CHECK(h->dof_names[0] == "j1" && h->dof_names[1] == "j2" && h->dof_names[2] == "slide");
  CHECK(std::isinf(h->dof_lower[1]) && std::isinf(h->dof_upper[1]));
  for (int l = 1; l < h->num_links(); ++l) CHECK(h->link_parent[l] < l);
  // mj2 = 2 * (-0.5 q + 0.1) - 0.2 = -q + 0
  for (const auto& j : h->joints)
    if (j.name == "mj2") {
      CHECK(j.is_mimic && j.dof == 0);
      CHECK_NEAR(j.multiplier, -1.0, 1e-15);
      CHECK_NEAR(j.offset, 0.0, 1e-15);
    }
  CHECK(h->num_points() == 300);
  for (int i = 1; i < h->num_points(); ++i) CHECK(h->point_link[i] >= h->point_link[i - 1]);
  // Neighbours are skipped: palm-f1 (parent/child) is not a pair, f1-m1 is.
  bool palm_f1 = false, f1_m1 = false;
  auto idx = [&](const std::string& n) { return int(std::find(h->link_names.begin(), h->link_names.end(), n) - h->link_names.begin()); };
  for (auto& p : h->collision_pairs) {
    if (p.first == idx("palm") && p.second == idx("f1")) palm_f1 = true;
    if (p.first == idx("f1") && p.second == idx("m1")) f1_m1 = true;
  }
  CHECK(!palm_f1 && f1_m1);
  // f2 and tip are one body (fixed joint): no pair between them.
  for (auto& p : h->collision_pairs) CHECK(!(p.first == idx("tip") && p.second == idx("f2")));
}

TEST(points_are_deterministic_and_on_surface) {
  auto a = load(kHand, "", 500), b = load(kHand, "", 500);
  CHECK(a->point_local == b->point_local);
  HandOptions o;
  o.n_points = 500;
  o.seed = 7;
  auto c = build_hand(parse_urdf(kHand, "t"), "", o);
  CHECK(c->point_local != a->point_local);
  // Points on the sphere link lie on its surface with radial normals.
  for (int i = 0; i < a->num_points(); ++i)
    if (a->link_names[a->point_link[i]] == "f2") {
      CHECK(std::abs(a->point_local[i].norm() - 0.012) < 1e-3);
      CHECK(a->point_normal[i].dot(a->point_local[i].normalized()) > 0.95);
    }
}

TEST(fk_single_revolute) {
  const char* xml = R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3"/></joint></robot>)";
  auto h = load(xml, "", 0);
  std::vector<Pose> poses(2);
  const double base[7] = {1, 2, 3, 0, 0, 0, 2};  // unnormalised identity quaternion
  const double q[1] = {M_PI / 2};
  fk_link_poses(*h, base, q, poses.data());
  CHECK((poses[1].p - Vec3(1, 2, 3.1)).norm() < 1e-15);
  CHECK((poses[1].R * Vec3::UnitX() - Vec3::UnitY()).norm() < 1e-15);
}

TEST(base_link_below_a_movable_joint) {
  // Cutting at f1 (moved by revolute j1): j1 becomes the free base pose, not a dof; the
  // mimic joints of j1 are then outside the hand, which is an error only if they are in it.
  auto sub = load(kHand, "f1", 50);
  CHECK(sub->num_dofs() == 1 && sub->dof_names[0] == "j2");
  CHECK(sub->num_links() == 3);
}

TEST(fk_prismatic_and_base_subtree) {
  auto full = load(kHand, "", 0);
  auto sub = load(kHand, "palm", 0);
  CHECK(sub->num_links() == 7 && sub->link_names[0] == "palm");
  CHECK(sub->num_dofs() == 3);
  // With base_link, the subtree's link poses equal the full model's relative to palm.
  Rng rng(5);
  const std::vector<double> base = random_base(rng);
  const double q[3] = {0.3, -1.2, 0.02};
  std::vector<Pose> pf(full->num_links()), ps(sub->num_links());
  const double ident[7] = {0, 0, 0, 0, 0, 0, 1};
  fk_link_poses(*full, ident, q, pf.data());
  fk_link_poses(*sub, base.data(), q, ps.data());
  const Pose palm_inv = pf[1].inverse();
  const Pose b0 = ps[0];
  for (int l = 0; l < sub->num_links(); ++l) {
    const Pose rel = b0 * (palm_inv * pf[l + 1]);
    CHECK((rel.p - ps[l].p).norm() < 1e-14 && (rel.R - ps[l].R).norm() < 1e-14);
  }
}

// adj_rotate_world: gradient of <G, rotate_world(w, R)> with respect to w, at w = 0.
TEST(adj_rotate_world) {
  Rng rng(8);
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> q = {2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1};
    const Mat3 R = quat_to_matrix(q.data()), G = Mat3::Random();
    const Vec3 m = adj_rotate_world(R, G);
    auto L = [&](const std::vector<double>& w) { return G.cwiseProduct(rotate_world(Vec3(w[0], w[1], w[2]), R)).sum(); };
    worst = std::max(worst, check::fd_relative_error(L, {0, 0, 0}, {m.x(), m.y(), m.z()}, 1e-6));
  }
  CHECK((rotate_world(Vec3::Zero(), Mat3::Identity()) - Mat3::Identity()).norm() == 0);
  std::printf("    adj_rotate_world: max relative error %.3g\n", worst);
  CHECK(worst < 1e-7);
}

// adj_quat_to_matrix: gradient of <G, R(q / |q|)> with respect to the unnormalised q.
TEST(adj_quat_to_matrix) {
  Rng rng(9);
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> q = {2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1};
    const Mat3 G = Mat3::Random();
    const Mat3 R = quat_to_matrix(q.data());
    std::vector<double> an(4, 0.0);
    adj_quat_to_matrix(q.data(), an.data(), adj_rotate_world(R, G));
    auto L = [&](const std::vector<double>& x) { return G.cwiseProduct(quat_to_matrix(x.data())).sum(); };
    worst = std::max(worst, check::fd_relative_error(L, q, an, 1e-7));
    // No radial component: scaling q does not change R.
    CHECK(std::abs(an[0] * q[0] + an[1] * q[1] + an[2] * q[2] + an[3] * q[3]) < 1e-9);
  }
  std::printf("    adj_quat_to_matrix: max relative error %.3g\n", worst);
  CHECK(worst < 1e-7);
}

// adj_fk_link_poses from a random linear function of all link poses.
TEST(adj_fk_link_poses) {
  auto h = load(kHand, "", 0);
  const int nl = h->num_links(), nd = h->num_dofs();
  Rng rng(11);
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> x = random_base(rng);
    for (int d = 0; d < nd; ++d) x.push_back(2 * rng.uniform() - 1);
    std::vector<Mat3> GR(nl);
    std::vector<Vec3> Gp(nl);
    for (int l = 0; l < nl; ++l) {
      GR[l] = Mat3::Random();
      Gp[l] = Vec3::Random();
    }
    auto L = [&](const std::vector<double>& v) {
      std::vector<Pose> P(nl);
      fk_link_poses(*h, v.data(), v.data() + 7, P.data());
      double s = 0;
      for (int l = 0; l < nl; ++l) s += (GR[l].cwiseProduct(P[l].R)).sum() + Gp[l].dot(P[l].p);
      return s;
    };
    std::vector<Pose> P(nl);
    fk_link_poses(*h, x.data(), x.data() + 7, P.data());
    std::vector<Vec3> F(nl), M(nl);
    for (int l = 0; l < nl; ++l) {
      F[l] = Gp[l];
      M[l] = adj_rotate_world(P[l].R, GR[l]) + P[l].p.cross(Gp[l]);
    }
    std::vector<double> an(7 + nd, 0.0);  // adj_base (7) then adj_q (nd), checked together
    double *adj_base = an.data(), *adj_q = an.data() + 7;
    adj_fk_link_poses(*h, x.data(), x.data() + 7, P.data(), F.data(), M.data(), adj_base, adj_q);
    worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-6));
  }
  std::printf("    adj_fk_link_poses (adj_base, adj_q): max relative error %.3g\n", worst);
  CHECK(worst < 1e-6);
}

// Points and normals (link_point / link_direction and their adjoints).
TEST(adj_fk_points_and_normals) {
  auto h = load(kHand, "", 200);
  const int nl = h->num_links(), nd = h->num_dofs(), np = h->num_points();
  Rng rng(12);
  double worst = 0;
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<double> x = random_base(rng);
    for (int d = 0; d < nd; ++d) x.push_back(2 * rng.uniform() - 1);
    std::vector<Vec3> gx(np), gn(np);
    for (int i = 0; i < np; ++i) {
      gx[i] = Vec3::Random();
      gn[i] = Vec3::Random();
    }
    auto L = [&](const std::vector<double>& v) {
      std::vector<Pose> P(nl);
      fk_link_poses(*h, v.data(), v.data() + 7, P.data());
      double s = 0;
      for (int i = 0; i < np; ++i) {
        const Pose& T = P[h->point_link[i]];
        s += gx[i].dot(link_point(T, h->point_local[i])) + gn[i].dot(link_direction(T, h->point_normal[i]));
      }
      return s;
    };
    std::vector<Pose> P(nl);
    fk_link_poses(*h, x.data(), x.data() + 7, P.data());
    std::vector<Vec3> F(nl, Vec3::Zero()), M(nl, Vec3::Zero());
    for (int i = 0; i < np; ++i) {
      const Pose& T = P[h->point_link[i]];
      adj_link_point(link_point(T, h->point_local[i]), gx[i], F[h->point_link[i]], M[h->point_link[i]]);
      adj_link_direction(link_direction(T, h->point_normal[i]), gn[i], M[h->point_link[i]]);
    }
    std::vector<double> an(7 + nd, 0.0);
    adj_fk_link_poses(*h, x.data(), x.data() + 7, P.data(), F.data(), M.data(), an.data(), an.data() + 7);
    worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-6));
  }
  std::printf("    adj_fk points+normals: max relative error %.3g\n", worst);
  CHECK(worst < 1e-6);
}

static std::string model_error(const std::string& xml, const std::string& base = "") {
  try {
    load(xml.c_str(), base, 10);
  } catch (const Error& e) {
    return std::to_string(int(e.status())) + ":" + e.what();
  }
  return "no error";
}

// The points of the contact kernels are the points of Pose::apply, to the last bit.
TEST(transform_points_matches_pose_apply) {
  Rng rng(5);
  const int n = 1003;
  std::vector<double> lx(n), ly(n), lz(n), x(n), y(n), z(n);
  int differ = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Pose T;
    T.R = Eigen::Quaterniond(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5)
              .normalized()
              .toRotationMatrix();
    T.p = Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) * 0.2;
    for (int i = 0; i < n; ++i)
      lx[i] = 0.1 * (rng.uniform() - 0.5), ly[i] = 0.1 * (rng.uniform() - 0.5), lz[i] = 0.1 * (rng.uniform() - 0.5);
    lx[5] = ly[5] = lz[5] = 0.0, lx[6] = -0.0;  // the origin, and a zero of each sign
    transform_points(T, n, lx.data(), ly.data(), lz.data(), x.data(), y.data(), z.data());
    for (int i = 0; i < n; ++i) {
      const Vec3 p = T.apply(Vec3(lx[i], ly[i], lz[i]));
      const double got[3] = {x[i], y[i], z[i]};
      differ += std::memcmp(p.data(), got, sizeof got) != 0;  // bitwise, signs of zero included
    }
  }
  std::printf("    transform_points: %d of %d points differ from Pose::apply\n", differ, 20 * n);
  CHECK(differ == 0);
}

TEST(bad_urdfs_have_clear_errors) {
  auto has = [](const std::string& s, const std::string& part) {
    const bool ok = s.find(part) != std::string::npos;
    if (!ok) std::printf("    message was: %s\n", s.c_str());
    return ok;
  };
  CHECK(has(model_error("<robot name='x'><link name='a'>"), "malformed XML"));
  CHECK(has(model_error("<notrobot/>"), "no <robot>"));
  CHECK(has(model_error("<robot name='x'><link name='a'/><joint name='j' type='fixed'><parent link='a'/>"
                        "<child link='zz'/></joint></robot>"),
            "child link 'zz', which does not exist"));
  CHECK(has(model_error("<robot name='x'><link name='a'/><link name='b'/>"
                        "<joint name='j1' type='fixed'><parent link='a'/><child link='b'/></joint>"
                        "<joint name='j2' type='fixed'><parent link='b'/><child link='a'/></joint></robot>"),
            "cycle"));
  CHECK(has(model_error(kHand, "nope"), "base_link 'nope' is not a link"));
  CHECK(has(model_error("<robot name='x'><link name='a'/><link name='b'/>"
                        "<joint name='j' type='floating'><parent link='a'/><child link='b'/></joint></robot>"),
            "type 'floating'"));
  CHECK(has(model_error("<robot name='x'><link name='a'/><link name='b'/>"
                        "<joint name='j' type='revolute'><parent link='a'/><child link='b'/><limit lower='0' upper='1'/>"
                        "<mimic joint='ghost'/></joint></robot>"),
            "mimics joint 'ghost'"));
  CHECK(has(model_error("<robot name='x'><link name='a'/><link name='b'/>"
                        "<joint name='j' type='revolute'><parent link='a'/><child link='b'/><origin xyz='0 nan 0'/>"
                        "<limit lower='0' upper='1'/></joint></robot>"),
            "not finite"));
  CHECK(has(model_error("<robot name='x'><link name='a'><visual><geometry><box size='1 1 1'/></geometry></visual>"
                        "<collision><geometry><mesh filename='package://nopkg/m.stl'/></geometry></collision></link></robot>"),
            "package 'nopkg' not found"));
  CHECK(has(model_error("<robot name='x'><link name='a'><collision><geometry><mesh filename='/no/such/file.stl'/>"
                        "</geometry></collision></link></robot>"),
            "cannot open mesh file"));
  CHECK(has(model_error("<robot name='x'><link name='a'/><link name='b'/></robot>"), "2 root links"));
}

TEST_MAIN("kinematics")
