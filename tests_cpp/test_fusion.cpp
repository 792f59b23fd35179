// Objects from depth and points (fusion.cpp) at small sizes, so the sanitizer build covers
// them: render a box, fuse it back, check the surface is closed and in place.
#include <cstdio>
#include <map>

#include "check.hpp"
#include "common/error.hpp"
#include "mesh/mass_properties.hpp"
#include "sdf/fusion.hpp"

using namespace graspd;

static Pose look_at(const Vec3& eye, const Vec3& target) {
  const Vec3 z = (target - eye).normalized();
  Vec3 x = z.cross(Vec3::UnitZ());
  if (x.norm() < 1e-9) x = Vec3::UnitX();
  x.normalize();
  const Vec3 y = z.cross(x);
  Pose P;
  P.R.col(0) = x;
  P.R.col(1) = y;
  P.R.col(2) = z;
  P.p = eye;
  return P;
}

// Every edge of a closed, consistently wound mesh appears once in each direction.
static bool closed(const TriMesh& m) {
  std::map<std::pair<int, int>, int> e;
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) e[{f[k], f[(k + 1) % 3]}]++;
  for (const auto& [ab, n] : e) {
    auto it = e.find({ab.second, ab.first});
    if (n != 1 || it == e.end() || it->second != 1) return false;
  }
  return !m.faces.empty();
}

TEST(fuse_rendered_box) {
  const TriMesh box = make_box(Vec3(0.06, 0.04, 0.05));
  const MeshQuery mq(box);
  const int64_t H = 48, W = 64;
  std::vector<std::vector<float>> imgs;
  std::vector<DepthView> views;
  for (int el = 0; el < 3; ++el)
    for (int az = 0; az < 5; ++az) {
      const double e = (-40 + 40 * el) * M_PI / 180, a = az * 2 * M_PI / 5;
      DepthView v;
      v.H = H, v.W = W, v.fx = v.fy = 60, v.cx = (W - 1) / 2.0, v.cy = (H - 1) / 2.0;
      v.cam_to_obj = look_at(0.3 * Vec3(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)), Vec3::Zero());
      imgs.emplace_back(size_t(H * W));
      render_depth(mq, v, imgs.back().data(), nullptr);
      views.push_back(v);
    }
  for (size_t k = 0; k < views.size(); ++k) views[k].depth = imgs[k].data();
  FusionOptions o;
  o.lo = Vec3(-0.05, -0.05, -0.05);
  o.hi = Vec3(0.05, 0.05, 0.05);
  o.resolution = 48;
  const TriMesh m = field_mesh(fuse_depth(views, o));
  CHECK(closed(m));
  const double vol = mass_properties(m, 1.0).volume, truth = 0.06 * 0.04 * 0.05;
  std::printf("    fused box: %zu triangles, volume %.4g (true %.4g)\n", m.faces.size(), vol, truth);
  CHECK(std::abs(vol - truth) < 0.1 * truth);
  // Every fused vertex within 1.5 node spacings of the box surface (coarse pixels).
  const double h = 0.1 / 47;
  double worst = 0;
  for (const Vec3& p : m.vertices) worst = std::max(worst, mq.closest(p).dist);
  CHECK(worst < 1.5 * h);
  // Bad input: zero focal length, all-zero depth.
  std::vector<DepthView> bad = {views[0]};
  bad[0].fx = 0;
  bool threw = false;
  try {
    fuse_depth(bad, o);
  } catch (const Error& e) {
    threw = e.status() == GRASPD_ERR_INVALID_ARGUMENT;
  }
  CHECK(threw);
  std::vector<float> zeros(size_t(H * W), 0.0f);
  bad[0] = views[0];
  bad[0].depth = zeros.data();
  threw = false;
  try {
    fuse_depth(bad, o);
  } catch (const Error& e) {
    threw = std::string(e.what()).find("no valid depth") != std::string::npos;
  }
  CHECK(threw);
}

// Segmentation masks: a 0 depth inside the mask is dropout (the box stays whole), a mask 0 is
// background whatever the depth says (masking the box out of one view carves it); and without
// masks, a floating box seen from above only has no solid slab below its bottom.
TEST(fuse_with_masks_and_carving) {
  const TriMesh box = make_box(Vec3(0.06, 0.04, 0.05));
  const MeshQuery mq(box);
  const int64_t H = 48, W = 64;
  std::vector<std::vector<float>> imgs;
  std::vector<std::vector<unsigned char>> masks;
  std::vector<DepthView> views;
  for (int el = 0; el < 3; ++el)
    for (int az = 0; az < 5; ++az) {
      const double e = (15 + 25 * el) * M_PI / 180, a = az * 2 * M_PI / 5;
      DepthView v;
      v.H = H, v.W = W, v.fx = v.fy = 60, v.cx = (W - 1) / 2.0, v.cy = (H - 1) / 2.0;
      v.cam_to_obj = look_at(0.3 * Vec3(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)), Vec3::Zero());
      imgs.emplace_back(size_t(H * W));
      render_depth(mq, v, imgs.back().data(), nullptr);
      masks.emplace_back(size_t(H * W));
      for (int64_t p = 0; p < H * W; ++p) masks.back()[size_t(p)] = imgs.back()[size_t(p)] > 0;
      views.push_back(v);
    }
  for (size_t k = 0; k < views.size(); ++k) views[k].depth = imgs[k].data();
  FusionOptions o;
  o.lo = Vec3(-0.05, -0.05, -0.05);
  o.hi = Vec3(0.05, 0.05, 0.05);
  o.resolution = 48;
  const double truth = 0.06 * 0.04 * 0.05;
  // Without masks, from 15-65 degrees: the low views see background below the bottom (1.5-2.2
  // cm below it every node under the box is seen by one of them; nearer, the hull's wedge that
  // no view sees may stay solid).
  const FusedField plain = fuse_depth(views, o);
  int64_t below = 0, solid_below = 0;
  for (int64_t k = 0; k < plain.dims[2]; ++k) {
    const double z = plain.origin.z() + plain.h * double(k);
    if (z > -0.040 || z < -0.047) continue;
    for (int64_t j = 0; j < plain.dims[1]; ++j)
      for (int64_t i = 0; i < plain.dims[0]; ++i) {
        const Vec3 x = plain.origin + plain.h * Vec3(double(i), double(j), double(k));
        if (std::abs(x.x()) > 0.03 || std::abs(x.y()) > 0.02) continue;  // under the box
        ++below;
        solid_below += plain.f[size_t((k * plain.dims[1] + j) * plain.dims[0] + i)] < 0;
      }
  }
  std::printf("    under the floating box: %lld of %lld nodes solid\n", (long long)solid_below, (long long)below);
  CHECK(below > 100 && solid_below * 20 < below);
  // A patch of dropout inside the mask of one view (a missing_is_free background without masks).
  std::vector<float> hole = imgs[6];
  for (int64_t r = H / 2 - 6; r < H / 2 + 6; ++r)
    for (int64_t q = W / 2 - 6; q < W / 2 + 6; ++q) hole[size_t(r * W + q)] = 0;
  std::vector<DepthView> dropped = views;
  dropped[6].depth = hole.data();
  const double vol_free = mass_properties(field_mesh(fuse_depth(dropped, o)), 1.0).volume;
  std::vector<DepthView> whole = views;
  for (size_t k = 0; k < views.size(); ++k) dropped[k].mask = whole[k].mask = masks[k].data();
  const double vol_masked = mass_properties(field_mesh(fuse_depth(dropped, o)), 1.0).volume;
  // The reference: the same masks without the patch (the views from above leave a wedge under
  // the box that none of them sees, so it is not the box's own volume).
  const double vol_whole = mass_properties(field_mesh(fuse_depth(whole, o)), 1.0).volume;
  std::printf("    dropout patch: volume %.4g without masks, %.4g with, %.4g without the patch (box %.4g)\n",
              vol_free, vol_masked, vol_whole, truth);
  CHECK(std::abs(vol_masked - vol_whole) < 0.02 * vol_whole);
  CHECK(vol_free < 0.8 * vol_whole);
  // Mask the box out of one view: background along every ray of it.
  std::vector<unsigned char> none(size_t(H * W), 0);
  std::vector<DepthView> cut = dropped;
  cut[6].depth = imgs[6].data();
  cut[6].mask = none.data();
  const TriMesh carved = field_mesh(fuse_depth(cut, o));
  CHECK(carved.faces.empty() || mass_properties(carved, 1.0).volume < 0.2 * truth);
  // Masks for some views only are refused.
  cut[3].mask = nullptr;
  bool threw = false;
  try {
    fuse_depth(cut, o);
  } catch (const Error& e) {
    threw = std::string(e.what()).find("give a mask for every image or for none") != std::string::npos;
  }
  CHECK(threw);
}

TEST(fuse_oriented_points) {
  const TriMesh box = make_box(Vec3(0.06, 0.04, 0.05));
  std::vector<Vec3> pts, nrm;
  // A lattice of points on each face with the face normal.
  for (const auto& f : box.faces) {
    const Vec3 a = box.vertices[f[0]], b = box.vertices[f[1]], c = box.vertices[f[2]];
    const Vec3 n = (b - a).cross(c - a).normalized();
    for (int i = 0; i <= 30; ++i)
      for (int j = 0; i + j <= 30; ++j) {
        pts.push_back(a + (b - a) * (i / 30.0) + (c - a) * (j / 30.0));
        nrm.push_back(n);
      }
  }
  FusionOptions o;
  o.lo = Vec3(-0.05, -0.05, -0.05);
  o.hi = Vec3(0.05, 0.05, 0.05);
  o.resolution = 48;
  const TriMesh m = field_mesh(fuse_points(pts, nrm, o));
  CHECK(closed(m));
  const double vol = mass_properties(m, 1.0).volume, truth = 0.06 * 0.04 * 0.05;
  std::printf("    fused points: %zu triangles, volume %.4g (true %.4g)\n", m.faces.size(), vol, truth);
  CHECK(std::abs(vol - truth) < 0.05 * truth);
}

TEST_MAIN("fusion")
