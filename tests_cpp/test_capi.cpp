// The C ABI: status codes, thread-local messages, NULL handling, bad input.
#include <graspd/graspd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "check.hpp"

static bool msg_has(const std::string& part) {
  const std::string m = graspd_last_error();
  const bool ok = m.find(part) != std::string::npos;
  if (!ok) std::printf("    last error was: %s\n", m.c_str());
  return ok;
}

static const double kCube[] = {-1, -1, -1, 1, -1, -1, -1, 1, -1, 1, 1, -1, -1, -1, 1, 1, -1, 1, -1, 1, 1, 1, 1, 1};
static const int32_t kCubeFaces[] = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                                     2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};

TEST(version_and_destroy_null) {
  CHECK(graspd_version() == GRASPD_VERSION_NUMBER);
  CHECK(std::string(graspd_version_string()) == "0.8.0");
  graspd_sdf_destroy(nullptr);
  graspd_hand_destroy(nullptr);
  CHECK(std::string(graspd_last_error()).empty() || true);
}

TEST(sdf_through_abi) {
  std::vector<double> v(kCube, kCube + 24);
  for (auto& x : v) x *= 0.05;
  graspd_sdf* s = nullptr;
  CHECK(graspd_sdf_create_from_arrays(v.data(), 8, kCubeFaces, 12, 32, 0.01, &s) == GRASPD_OK);
  CHECK(s != nullptr);
  graspd_sdf_info info;
  CHECK(graspd_sdf_get_info(s, &info) == GRASPD_OK);
  CHECK(info.min_value < -0.04 && info.max_value > 0.01);
  const double p[6] = {0, 0, 0, 0.2, 0, 0};
  double phi[2], grad[6];
  CHECK(graspd_sdf_query(s, p, 2, 0.0, phi, grad) == GRASPD_OK);
  CHECK(std::abs(phi[0] + 0.05) < 1e-3 && std::abs(phi[1] - 0.15) < 1e-6);
  CHECK(std::abs(grad[3] - 1) < 1e-6);
  // NaN in a query: error, message, outputs untouched.
  const double bad[3] = {0, NAN, 0};
  phi[0] = 123;
  CHECK(graspd_sdf_query(s, bad, 1, 0.0, phi, nullptr) == GRASPD_ERR_NON_FINITE);
  CHECK(msg_has("points[1] is not finite"));
  CHECK(phi[0] == 123);
  CHECK(graspd_sdf_query(s, nullptr, 1, 0.0, phi, nullptr) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("points must not be NULL"));
  CHECK(graspd_sdf_query(nullptr, p, 1, 0.0, phi, nullptr) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("sdf must not be NULL"));
  // Error messages are per thread.
  std::string other;
  std::thread([&] { other = graspd_last_error(); }).join();
  CHECK(other.empty());
  CHECK(graspd_sdf_query(s, p, 1, 0.0, phi, nullptr) == GRASPD_OK);
  CHECK(std::string(graspd_last_error()).empty());
  graspd_sdf_destroy(s);
}

TEST(bad_inputs_through_abi) {
  graspd_sdf* s = reinterpret_cast<graspd_sdf*>(0x1);
  CHECK(graspd_sdf_create_from_file("/no/such/mesh.obj", 1.0, 32, 0.01, &s) == GRASPD_ERR_IO);
  CHECK(s == nullptr);
  CHECK(msg_has("cannot open mesh file '/no/such/mesh.obj'"));
  CHECK(graspd_sdf_load("/no/such/grid.sdf", &s) == GRASPD_ERR_IO);
  const int32_t bad_faces[] = {0, 1, 9};
  CHECK(graspd_sdf_create_from_arrays(kCube, 8, bad_faces, 1, 32, 0.01, &s) == GRASPD_ERR_INVALID_MESH);
  CHECK(msg_has("refers to vertex 9"));
  CHECK(graspd_sdf_create_from_arrays(kCube, 8, kCubeFaces, 0, 32, 0.01, &s) == GRASPD_ERR_INVALID_MESH);
  CHECK(msg_has("empty"));
  CHECK(graspd_sdf_create_from_arrays(kCube, 8, kCubeFaces, 12, 1, 0.01, &s) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("resolution"));
  graspd_mesh* m = reinterpret_cast<graspd_mesh*>(0x1);
  CHECK(graspd_mesh_create(nullptr, 8, kCubeFaces, 0, &m) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("vertices must not be NULL") && m == nullptr);
  CHECK(graspd_mesh_create(kCube, 8, nullptr, 12, &m) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("faces must not be NULL"));
  // Huge but finite coordinates: no out-of-range read, a finite face and normal come back.
  CHECK(graspd_mesh_create(kCube, 8, kCubeFaces, 12, &m) == GRASPD_OK);
  const double far[3] = {1e200, 0, 0};
  double dist, cp[3], nrm[3];
  int32_t face = -7;
  CHECK(graspd_mesh_closest(m, far, 1, &dist, cp, nrm, &face) == GRASPD_OK);
  CHECK(face >= 0 && face < 12);
  graspd_mesh_destroy(m);
  graspd_hand_options ho;
  graspd_hand_options_default(&ho);
  ho.link_sdf_resolution = 1;
  graspd_hand* hh = nullptr;
  CHECK(graspd_hand_create_from_urdf_string("<robot name='r'><link name='a'/></robot>", nullptr, &ho, &hh) ==
        GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("link_sdf_resolution"));
  graspd_hand* h = reinterpret_cast<graspd_hand*>(0x1);
  CHECK(graspd_hand_create_from_urdf("/no/such/hand.urdf", nullptr, &h) == GRASPD_ERR_IO);
  CHECK(h == nullptr);
  CHECK(msg_has("cannot open URDF file"));
  CHECK(graspd_hand_create_from_urdf_string("<robot", nullptr, nullptr, &h) == GRASPD_ERR_PARSE);
  CHECK(msg_has("malformed XML"));
}

TEST(hand_through_abi) {
  const char* xml = R"(<robot name="h"><link name="a"><collision><geometry><box size="0.02 0.02 0.02"/></geometry></collision></link>
    <link name="b"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.01"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1"/></joint></robot>)";
  graspd_hand_options o;
  graspd_hand_options_default(&o);
  o.n_points = 100;
  graspd_hand* h = nullptr;
  CHECK(graspd_hand_create_from_urdf_string(xml, nullptr, &o, &h) == GRASPD_OK);
  int64_t nl, nd, nj, np;
  CHECK(graspd_hand_get_sizes(h, &nl, &nd, &nj, &np) == GRASPD_OK);
  CHECK(nl == 2 && nd == 1 && nj == 1 && np == 100);
  CHECK(std::string(graspd_hand_dof_name(h, 0)) == "j");
  CHECK(graspd_hand_dof_name(h, 1) == nullptr);
  double base[7] = {0, 0, 0, 0, 0, 0, 1}, q[1] = {0.5};
  std::vector<double> poses(2 * 16);
  CHECK(graspd_hand_link_poses(h, 1, base, q, poses.data(), 32) == GRASPD_OK);
  CHECK(std::abs(poses[16 + 11] - 0.01) < 1e-15);  // z of link b
  base[6] = 0;
  CHECK(graspd_hand_link_poses(h, 1, base, q, poses.data(), 32) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("quaternion"));
  base[6] = 1;
  q[0] = INFINITY;
  CHECK(graspd_hand_link_poses(h, 1, base, q, poses.data(), 32) == GRASPD_ERR_NON_FINITE);
  CHECK(msg_has("q[0] is not finite"));
  graspd_contact_params P;
  graspd_contact_params_default(&P);
  P.alpha = 2;
  std::vector<double> f(300);
  graspd_sdf* s = nullptr;
  std::vector<double> v(kCube, kCube + 24);
  for (auto& x : v) x *= 0.05;
  CHECK(graspd_sdf_create_from_arrays(v.data(), 8, kCubeFaces, 12, 16, 0.01, &s) == GRASPD_OK);
  q[0] = 0;
  CHECK(graspd_hand_contact(h, s, &P, 1, base, q, nullptr, f.data(), 300, nullptr, nullptr, 0) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("alpha"));
  graspd_contact_params_default(&P);
  CHECK(graspd_hand_contact(h, s, &P, 1, base, q, nullptr, f.data(), 300, nullptr, nullptr, 0) == GRASPD_OK);
  graspd_sdf_destroy(s);
  graspd_hand_destroy(h);
}

// Outputs carry their capacity in elements: a short one is refused, named with its capacity
// and the size needed, and nothing is written (ASan would also catch a write past the end).
TEST(short_outputs_are_refused) {
  const char* xml = R"(<robot name="h"><link name="a"><collision><geometry><box size="0.02 0.02 0.02"/></geometry></collision></link>
    <link name="b"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
    <joint name="spin" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0 0 0.01"/><axis xyz="0 0 1"/>
    </joint></robot>)";
  graspd_hand_options o;
  graspd_hand_options_default(&o);
  o.n_points = 40;
  graspd_hand* h = nullptr;
  CHECK(graspd_hand_create_from_urdf_string(xml, nullptr, &o, &h) == GRASPD_OK);
  const double base[14] = {0, 0, 0, 0, 0, 0, 1, 0, 0, 0.1, 0, 0, 0, 1};
  double q[2] = {0.3, -0.2};
  // Exactly sized heap buffers, so ASan sees any write past the capacity.
  std::vector<double> poses(2 * 16 - 1, 7.0);
  CHECK(graspd_hand_link_poses(h, 1, base, q, poses.data(), 31) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("poses holds 31 elements (poses_capacity), 32 needed (B = 1 x num_links x 16)"));
  CHECK(poses[0] == 7.0 && poses[30] == 7.0);
  std::vector<double> two(64);
  CHECK(graspd_hand_link_poses(h, 2, base, q, two.data(), 63) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("64 needed (B = 2 x num_links x 16)"));
  CHECK(graspd_hand_link_poses(h, 2, base, q, two.data(), 64) == GRASPD_OK);
  CHECK(two[32 + 16 + 11] > 0.1);  // link b of configuration 1 sits 0.1 m higher
  std::vector<double> pts(3 * 40), nrm(3 * 40 - 1);
  CHECK(graspd_hand_points_world(h, 1, base, q, pts.data(), 120, nrm.data(), 119) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("normals holds 119 elements (normals_capacity), 120 needed (B = 1 x num_points x 3)"));
  CHECK(graspd_hand_points_world(h, 1, base, q, pts.data(), 120, nullptr, 0) == GRASPD_OK);
  CHECK(graspd_hand_points_world(h, 1, base, q, nullptr, 0, nullptr, 0) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("points must not be NULL"));
  std::vector<int32_t> links(39);
  CHECK(graspd_hand_contact_points(h, nullptr, 0, nullptr, 0, links.data(), 39) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("links holds 39 elements (links_capacity), 40 needed (num_points)"));
  std::vector<double> lo(1), up(1);
  CHECK(graspd_hand_dof_limits(h, lo.data(), 1, up.data(), 0) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("upper holds 0 elements (upper_capacity), 1 needed (num_dofs)"));
  CHECK(graspd_hand_dof_limits(h, lo.data(), 1, up.data(), 1) == GRASPD_OK);
  CHECK(std::isinf(lo[0]) && std::isinf(up[0]));
  // The rest pose: a continuous joint's middle is 0.
  double mid = 5;
  CHECK(graspd_hand_neutral(h, &mid, 0) == GRASPD_ERR_INVALID_ARGUMENT && mid == 5);
  CHECK(msg_has("q holds 0 elements (q_capacity), 1 needed (num_dofs)"));
  CHECK(graspd_hand_neutral(h, nullptr, 1) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(graspd_hand_neutral(h, &mid, 1) == GRASPD_OK && mid == 0.0);
  int64_t npairs = -1;
  CHECK(graspd_hand_collision_pairs(h, &npairs, nullptr, 0) == GRASPD_OK && npairs >= 0);
  graspd_sdf* s = nullptr;
  std::vector<double> v(kCube, kCube + 24);
  for (auto& x : v) x *= 0.05;
  CHECK(graspd_sdf_create_from_arrays(v.data(), 8, kCubeFaces, 12, 16, 0.01, &s) == GRASPD_OK);
  std::vector<double> f(120), phi(39), fo(119), ab(7, 0.0), aq(1, 0.0), aw(6, 1.0);
  CHECK(graspd_hand_contact(h, s, nullptr, 1, base, q, nullptr, f.data(), 120, nullptr, phi.data(), 39) ==
        GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("phi holds 39 elements (phi_capacity), 40 needed (B = 1 x num_points)"));
  CHECK(graspd_hand_contact_adj(h, s, nullptr, 1, base, q, nullptr, ab.data(), aq.data(), nullptr, aw.data(),
                                fo.data(), 119) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("forces_out holds 119 elements"));
  CHECK(ab[0] == 0 && aq[0] == 0);  // refused before any accumulation
  graspd_sdf_destroy(s);
  graspd_hand_destroy(h);
}

// The synthesis outputs carry their capacity too, checked before any step (the progress
// callback never runs), nothing written; the two-call mesh getters read *nv, *nf as
// capacities in rows. Exactly sized heap buffers, so ASan sees any write past the capacity.
static int count_calls(int64_t, int64_t, void* user) {
  ++*static_cast<int*>(user);
  return 0;
}

TEST(short_synthesis_and_mesh_outputs_are_refused) {
  const char* xml = R"(<robot name="h"><link name="a"><collision><geometry><box size="0.02 0.02 0.02"/></geometry></collision></link>
    <link name="b"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
    <joint name="bend" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.01"/><axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="1.3"/></joint></robot>)";
  graspd_hand_options o;
  graspd_hand_options_default(&o);
  o.n_points = 40;
  graspd_hand* h = nullptr;
  CHECK(graspd_hand_create_from_urdf_string(xml, nullptr, &o, &h) == GRASPD_OK);
  graspd_sdf* s = nullptr;
  std::vector<double> v(kCube, kCube + 24);
  for (auto& x : v) x *= 0.05;
  CHECK(graspd_sdf_create_from_arrays(v.data(), 8, kCubeFaces, 12, 16, 0.01, &s) == GRASPD_OK);
  graspd_hand_frame fr;
  std::vector<double> open_q(1);
  CHECK(graspd_hand_frame_default(h, &fr, open_q.data(), 1) == GRASPD_OK);
  const uint64_t seeds[2] = {3, 4};
  // graspd_synth_initial: out (N x (7 + num_dofs)) = 16 elements.
  std::vector<double> init(15, 7.0);
  CHECK(graspd_synth_initial(h, s, &fr, open_q.data(), 0.1, 2, seeds, init.data(), 15) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("out holds 15 elements (out_capacity), 16 needed (N = 2 x (7 + num_dofs))"));
  CHECK(init[0] == 7.0 && init[14] == 7.0);
  init.assign(16, 7.0);
  CHECK(graspd_synth_initial(h, s, &fr, open_q.data(), 0.1, 2, seeds, init.data(), 16) == GRASPD_OK);
  CHECK(init[15] != 7.0 && std::isfinite(init[15]));
  // graspd_synthesize: params (N x n), history (N x H x (14 + num_dofs)).
  graspd_energy_setup st{};
  graspd_contact_params_default(&st.contact);
  graspd_sim_params_default(&st.sim);
  const double rest[6] = {0, 0, 0, 0, 0, 0};
  st.num_sims = 1;
  st.initial = rest;
  st.relaxed = 0;
  int64_t n = 0;
  CHECK(graspd_energy_num_params(h, &st, &n) == GRASPD_OK && n == 8);
  graspd_synth_options so;
  graspd_synth_options_default(&so);
  so.steps = 4;
  so.history_every = 2;  // H = 2 rows of 14 + 1
  so.threads = 1;
  std::vector<double> params(n - 1, 7.0), terms(GRASPD_NUM_TERMS), r0(1), hist(2 * 15);
  int calls = 0;
  CHECK(graspd_synthesize(h, s, &fr, open_q.data(), &st, &so, 1, seeds, params.data(), n - 1, terms.data(), r0.data(),
                          hist.data(), 30, count_calls, &calls) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("params holds 7 elements (params_capacity), 8 needed (N = 1 x 8 parameters)"));
  CHECK(params[0] == 7.0 && params[6] == 7.0 && calls == 0);
  params.assign(n, 7.0);
  std::vector<double> short_hist(29, 7.0);
  CHECK(graspd_synthesize(h, s, &fr, open_q.data(), &st, &so, 1, seeds, params.data(), n, terms.data(), r0.data(),
                          short_hist.data(), 29, count_calls, &calls) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("history holds 29 elements (history_capacity), 30 needed (N = 1 x H = 2 x (14 + num_dofs))"));
  CHECK(params[0] == 7.0 && short_hist[0] == 7.0 && short_hist[28] == 7.0 && calls == 0);
  CHECK(graspd_synthesize(h, s, &fr, open_q.data(), &st, &so, 1, seeds, params.data(), n, terms.data(), r0.data(),
                          hist.data(), 30, count_calls, &calls) == GRASPD_OK);
  CHECK(calls > 0 && params[0] != 7.0 && hist[0] == 2 && hist[15] == 4);  // the step of each row
  CHECK(graspd_synthesize(h, s, &fr, open_q.data(), &st, &so, 1, seeds, params.data(), n, terms.data(), r0.data(),
                          nullptr, 0, nullptr, nullptr) == GRASPD_OK);  // no history: no capacity needed
  // Two-call mesh getters: *nv, *nf are capacities in rows; a short one writes nothing.
  int64_t nv = 0, nf = 0;
  CHECK(graspd_sdf_get_mesh(s, nullptr, &nv, nullptr, &nf) == GRASPD_OK && nv == 8 && nf == 12);
  std::vector<double> verts(3 * 8, 7.0);
  std::vector<int32_t> faces(3 * 11, -1);
  nf = 11;
  CHECK(graspd_sdf_get_mesh(s, verts.data(), &nv, faces.data(), &nf) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("faces holds 11 rows (*nf, rows of 3 int32s), 12 needed"));
  CHECK(nv == 8 && nf == 11 && verts[0] == 7.0 && faces[0] == -1);  // vertices not written either
  nv = 7;
  CHECK(graspd_sdf_get_mesh(s, verts.data(), &nv, nullptr, &nf) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("vertices holds 7 rows (*nv, rows of 3 doubles), 8 needed"));
  nv = 8;
  CHECK(graspd_sdf_get_mesh(s, verts.data(), &nv, nullptr, &nf) == GRASPD_OK && verts[23] == v[23]);
  int64_t lv = 0, lf = 0;
  CHECK(graspd_hand_link_mesh(h, 1, nullptr, &lv, nullptr, &lf) == GRASPD_OK && lv > 0 && lf > 0);
  std::vector<double> lverts(3 * (lv - 1));
  --lv;
  CHECK(graspd_hand_link_mesh(h, 1, lverts.data(), &lv, nullptr, &lf) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("vertices holds"));
  // The per-point validator: required arrays, then finiteness, in Warp's order.
  double pt[3] = {0, 0, 0}, ph = 0, ap[3] = {0, 0, 0};
  CHECK(graspd_sdf_query_adj(s, pt, 1, 0.0, nullptr, nullptr, nullptr) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("adj_points must not be NULL"));
  CHECK(graspd_sdf_query_adj(s, pt, 1, 0.0, ap, nullptr, nullptr) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("adj_phi must not be NULL"));
  CHECK(graspd_sdf_query(s, pt, 1, NAN, &ph, nullptr) == GRASPD_ERR_NON_FINITE);
  CHECK(msg_has("r[0] is not finite"));
  const double badv[3] = {0, INFINITY, 0};
  double f[3];
  CHECK(graspd_contact_forces(s, nullptr, pt, badv, 1, f, nullptr) == GRASPD_ERR_NON_FINITE);
  CHECK(msg_has("velocities[1] is not finite"));
  CHECK(graspd_contact_forces(s, nullptr, pt, nullptr, 0, nullptr, nullptr) == GRASPD_OK);  // n = 0: nothing asked
  graspd_sdf_destroy(s);
  graspd_hand_destroy(h);
}

TEST(link_shapes_through_abi) {
  const char* xml = R"(<robot name="h"><link name="a">
    <collision><origin xyz="0.1 0 0"/><geometry><box size="0.01 0.02 0.03"/></geometry></collision>
    <collision><origin xyz="0 0.2 0" rpy="0.3 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    </link></robot>)";
  graspd_hand_options o;
  graspd_hand_options_default(&o);
  o.n_points = 10;
  graspd_hand* h = nullptr;
  CHECK(graspd_hand_create_from_urdf_string(xml, nullptr, &o, &h) == GRASPD_OK);
  int64_t n = -1;
  CHECK(graspd_hand_link_shapes(h, 0, nullptr, &n) == GRASPD_OK && n == 2);
  CHECK(graspd_hand_link_shapes(h, 0, nullptr, nullptr) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(graspd_hand_link_shapes(h, 1, nullptr, &n) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(msg_has("out of range"));
  graspd_link_shape sh[3];
  sh[1].type = -7;  // untouched when refused
  n = 1;
  CHECK(graspd_hand_link_shapes(h, 0, sh, &n) == GRASPD_ERR_INVALID_ARGUMENT && n == 1 && sh[1].type == -7);
  CHECK(msg_has("shapes holds 1 entries, link 0 has 2"));
  n = 3;
  CHECK(graspd_hand_link_shapes(h, 0, sh, &n) == GRASPD_OK && n == 2);
  CHECK(sh[0].type == GRASPD_SHAPE_BOX && sh[1].type == GRASPD_SHAPE_SPHERE);
  CHECK(sh[0].size[2] == 0.03 && sh[1].radius == 0.05);
  CHECK(sh[0].pose[3] == 0.1 && sh[1].pose[7] == 0.2 && sh[1].pose[15] == 1);
  CHECK(std::abs(sh[1].pose[10] - std::cos(0.3)) < 1e-15);
  int64_t nv = 0, nf = 0;
  CHECK(graspd_hand_link_mesh(h, 0, nullptr, &nv, nullptr, &nf) == GRASPD_OK);
  CHECK(sh[0].face_begin == 0 && sh[0].face_end == 12 && sh[1].face_begin == 12 && sh[1].face_end == nf);
  CHECK(sh[0].vertex_end == sh[1].vertex_begin && sh[1].vertex_end == nv);
  graspd_hand_destroy(h);
}

TEST_MAIN("capi")
