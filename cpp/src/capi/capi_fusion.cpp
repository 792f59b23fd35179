// C ABI of objects from depth images and point clouds, and of the depth renderer.
#include "capi/capi_internal.hpp"
#include "sdf/fusion.hpp"

using namespace graspd::capi;
using graspd::fail;

namespace {

graspd::FusionOptions fusion_options(const double* bounds, int64_t resolution, double trunc, const double* plane) {
  need(bounds, "bounds");
  need_finite(bounds, 6, "bounds");
  graspd::FusionOptions o;
  o.lo = graspd::load3(bounds);
  o.hi = graspd::load3(bounds + 3);
  o.resolution = resolution;
  if (!std::isfinite(trunc) || trunc < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "trunc must be >= 0 (0: 3 voxels)");
  o.trunc = trunc;
  if (plane) {
    need_finite(plane, 4, "plane");
    const graspd::Vec3 n = graspd::load3(plane);
    if (!(n.norm() > 1e-12)) fail(GRASPD_ERR_INVALID_ARGUMENT, "plane normal is zero");
    o.has_plane = true;
    o.plane_n = n / n.norm();
    o.plane_d = plane[3] / n.norm();
  }
  return o;
}

graspd::Pose pose_of(const double* m, int64_t v) {
  need_finite(m, 16, "poses");
  graspd::Pose P;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) P.R(r, c) = m[4 * r + c];
    P.p[r] = m[4 * r + 3];
  }
  if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "pose ", v, ": the last row of a 4x4 rigid transform must be 0 0 0 1");
  return P;
}

void finish_sdf(graspd::TriMesh mesh, int64_t sdf_resolution, double padding, graspd_sdf** out) {
  if (mesh.faces.empty())
    fail(GRASPD_ERR_INVALID_MESH, "no surface was fused: is the object inside the bounds and seen by the data?");
  auto s = std::make_unique<graspd_sdf>();
  s->grid = graspd::build_sdf(mesh, sdf_resolution, padding);
  s->mesh = std::move(mesh);
  *out = s.release();
}

}  // namespace

extern "C" {

namespace {
std::vector<graspd::DepthView> depth_views(const float* depth, const uint8_t* masks, int64_t N, int64_t H,
                                           int64_t W, const double* intrinsics, const double* poses) {
  need_count(N, "N");
  if (N == 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "fusion needs at least one depth image");
  if (H <= 0 || W <= 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "image size must be positive, got ", H, " x ", W);
  need(depth, "depth");
  need(intrinsics, "intrinsics");
  need(poses, "poses");
  need_finite(intrinsics, 4 * N, "intrinsics");
  std::vector<graspd::DepthView> views(static_cast<size_t>(N));
  for (int64_t v = 0; v < N; ++v) {
    graspd::DepthView& c = views[size_t(v)];
    c.depth = depth + v * H * W;
    c.mask = masks ? masks + v * H * W : nullptr;
    c.H = H;
    c.W = W;
    c.fx = intrinsics[4 * v];
    c.fy = intrinsics[4 * v + 1];
    c.cx = intrinsics[4 * v + 2];
    c.cy = intrinsics[4 * v + 3];
    c.cam_to_obj = pose_of(poses + 16 * v, v);
  }
  return views;
}
}  // namespace

graspd_status graspd_depth_fuse_field(const float* depth, const uint8_t* masks, int64_t N, int64_t H, int64_t W,
                                      const double* intrinsics, const double* poses, const double* bounds, int64_t resolution, double trunc,
                                      const double* plane, int missing_is_free, int64_t* dims, double* origin,
                                      double* spacing, float* values, int64_t values_capacity) {
  return guard([&] {
    need(dims, "dims");
    graspd::FusionOptions o = fusion_options(bounds, resolution, trunc, plane);
    o.missing_is_free = missing_is_free != 0;
    const std::vector<graspd::DepthView> views = depth_views(depth, masks, N, H, W, intrinsics, poses);
    graspd::FusedField F;
    double tr;
    graspd::field_layout(o, F, tr);
    const int64_t size = F.dims[0] * F.dims[1] * F.dims[2];
    if (values && values_capacity < size)  // before fusing, and before writing anything
      fail(GRASPD_ERR_INVALID_ARGUMENT, "values holds ", values_capacity, " floats, the field needs ", size,
           " (values_capacity)");
    if (values) F = graspd::fuse_depth(views, o);  // else the sizes only
    for (int k = 0; k < 3; ++k) dims[k] = F.dims[k];
    if (origin) graspd::store3(origin, F.origin);
    if (spacing) *spacing = F.h;
    if (values) std::copy(F.f.begin(), F.f.end(), values);
  });
}

graspd_status graspd_sdf_create_from_depth(const float* depth, const uint8_t* masks, int64_t N, int64_t H, int64_t W,
                                           const double* intrinsics, const double* poses, const double* bounds, int64_t resolution, double trunc,
                                           const double* plane, int missing_is_free, int64_t sdf_resolution,
                                           double padding, graspd_sdf** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    graspd::FusionOptions o = fusion_options(bounds, resolution, trunc, plane);
    o.missing_is_free = missing_is_free != 0;
    const std::vector<graspd::DepthView> views = depth_views(depth, masks, N, H, W, intrinsics, poses);
    const graspd::FusedField F = graspd::fuse_depth(views, o);
    finish_sdf(graspd::field_mesh(F), sdf_resolution > 0 ? sdf_resolution : resolution, padding, out);
  });
}

graspd_status graspd_sdf_create_from_points(const double* points, const double* normals, int64_t n,
                                            const double* bounds, int64_t resolution, double trunc, const double* plane,
                                            int64_t sdf_resolution, double padding, graspd_sdf** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    need_count(n, "n");
    if (n == 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "fusion needs at least one point");
    need(points, "points");
    need(normals, "normals");
    const graspd::FusionOptions o = fusion_options(bounds, resolution, trunc, plane);
    std::vector<graspd::Vec3> p(static_cast<size_t>(n)), nn(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) {
      p[size_t(i)] = graspd::load3(points + 3 * i);
      nn[size_t(i)] = graspd::load3(normals + 3 * i);
    }
    const graspd::FusedField F = graspd::fuse_points(p, nn, o);
    finish_sdf(graspd::field_mesh(F), sdf_resolution > 0 ? sdf_resolution : resolution, padding, out);
  });
}

graspd_status graspd_mesh_render_depth(const graspd_mesh* mesh, int64_t H, int64_t W, const double* intrinsics,
                                       const double* pose, float* depth, float* normals) {
  return guard([&] {
    need(mesh, "mesh");
    need(intrinsics, "intrinsics");
    need_finite(intrinsics, 4, "intrinsics");
    need(pose, "pose");
    need(depth, "depth");
    graspd::DepthView c;
    c.H = H;
    c.W = W;
    c.fx = intrinsics[0];
    c.fy = intrinsics[1];
    c.cx = intrinsics[2];
    c.cy = intrinsics[3];
    c.cam_to_obj = pose_of(pose, 0);
    graspd::render_depth(*mesh->query, c, depth, normals);
  });
}

}  // extern "C"
