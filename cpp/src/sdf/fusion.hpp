// Objects from depth images or oriented point clouds: a truncated signed distance (TSDF,
// KinectFusion-style) fused on a node grid with space carving, a watertight surface mesh
// extracted from it (marching tetrahedra), and that mesh's SDF grid (build_sdf), so a fused
// object answers queries, adjoints and mass properties exactly as a mesh object does.
// Also a depth renderer (sphere tracing against the exact mesh distance) for tests and demos.
#pragma once
#include <vector>

#include "mesh/mesh.hpp"
#include "mesh/mesh_query.hpp"

namespace graspd {

// Pinhole camera, OpenCV convention: x right, y down, z forward; pixel (row r, column c)
// looks along (c - cx) / fx, (r - cy) / fy, 1. cam_to_obj maps camera to object coordinates.
struct DepthView {
  const float* depth = nullptr;  // (H x W) z-depth [m], 0 = missing
  // (H x W) segmentation, 0 = not the object (background: free along the whole ray, whatever
  // the depth says), else the object (a 0 depth there is dropout: no information); nullptr = none.
  const unsigned char* mask = nullptr;
  int64_t H = 0, W = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Pose cam_to_obj;
};

struct FusionOptions {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // [m] region to fuse, object frame
  int64_t resolution = 128;                   // nodes along the longest side
  double trunc = 0;                           // [m] truncation distance (0: 3 node spacings)
  bool has_plane = false;                     // support plane n . x + d = 0: below (< 0) is free
  Vec3 plane_n = Vec3::UnitZ();
  double plane_d = 0;
  // Without masks, a missing pixel (depth 0) with no valid depth within 1 pixel: true =
  // background (the object's silhouette carves), false = no information (sensor dropout).
  // With masks the mask says what is background, and this flag does not apply.
  bool missing_is_free = true;
};

// A fused scalar field on nodes: f < 0 inside; |f| <= trunc.
struct FusedField {
  int64_t dims[3] = {0, 0, 0};
  Vec3 origin = Vec3::Zero();
  double h = 0;
  std::vector<float> f;  // (dims[2] x dims[1] x dims[0]) x fastest
};

// The node grid of a fusion (dims, origin, h; f left empty) and its truncation distance.
void field_layout(const FusionOptions& o, FusedField& F, double& trunc);

// Every node projects into every view (nearest pixel): d = depth(pixel) - z. |d| <= trunc: the
// view observes the node near the surface and votes d into a running mean (KinectFusion); d <
// -trunc: the node is hidden behind the surface. Visual-hull carving (missing_is_free, or
// masks): a node that any view sees through is free, where seeing through is a background
// pixel (a mask 0, or without masks a missing depth, with no object pixel within 1 pixel) or
// being in front of every depth within 1 pixel by more than trunc; otherwise observed nodes
// take the mean, and nodes only hidden are inside (the unseen underside and inside close).
// The 1-pixel band next to the object, and missing depth on it (dropout), tell nothing.
// Without carving (missing_is_free false, no masks) d > trunc votes trunc into the mean and a
// node no view observes is inside when any view hides it. Nodes no view sees are outside, as
// are nodes below the support plane and the grid's boundary layer.
FusedField fuse_depth(const std::vector<DepthView>& views, const FusionOptions& o);

// Oriented points (normals outward): every node within trunc of a point takes n . (x - p) of
// its closest point; the rest is signed by a flood fill from the grid boundary that the fused
// surface stops.
FusedField fuse_points(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, const FusionOptions& o);

// The zero level set as a closed, outward-wound triangle mesh (Freudenthal tetrahedra,
// vertices shared along grid edges).
TriMesh field_mesh(const FusedField& f);

// Depth (H x W, 0 where the ray misses) and, optionally, unit surface normals in the camera
// frame (H x W x 3), of a mesh seen by the camera.
void render_depth(const MeshQuery& mesh, const DepthView& cam, float* depth, float* normals);

}  // namespace graspd
