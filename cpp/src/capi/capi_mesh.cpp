// C ABI of exact mesh queries (evaluation: the true mesh, not a grid).
#include <cmath>
#include <memory>

#include "capi/capi_internal.hpp"
#include "common/parallel.hpp"
#include "mesh/mesh_query.hpp"

using namespace graspd::capi;
using graspd::fail;

namespace {
// Tree queries vary in cost from point to point: dynamic chunks of 256, always in parallel.
constexpr PointLoop kMeshLoop{256, 0};

graspd_status mesh_query(const graspd_mesh* mesh, const double* points, int64_t n, double* phi, double* closest,
                         double* normal, int32_t* face, bool signed_) {
  return guard([&] {
    need(mesh, "mesh");
    const PointBatch call = point_batch(n, {{points, "points", 3, PointIn::kFinite}},
                                        {{phi, signed_ ? "phi" : "dist", true}}, kMeshLoop);
    if (n == 0) return;
    const graspd::MeshQuery& Q = *mesh->query;
    call.run([&](int64_t i) {
      graspd::MeshQuery::Closest c;
      const graspd::Vec3 p = graspd::load3(points + 3 * i);
      if (signed_) {
        phi[i] = Q.signed_distance(p, &c);
      } else {
        c = Q.closest(p);
        phi[i] = c.dist;
      }
      if (closest) graspd::store3(closest + 3 * i, c.point);
      if (normal) graspd::store3(normal + 3 * i, Q.face_normal(c.face));
      if (face) face[i] = c.face;
    });
  });
}
}  // namespace

extern "C" {

graspd_status graspd_mesh_create(const double* vertices, int64_t nv, const int32_t* faces, int64_t nf,
                                 graspd_mesh** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    need_count(nv, "nv");
    need_count(nf, "nf");
    auto m = std::make_unique<graspd_mesh>();
    m->query = std::make_unique<graspd::MeshQuery>(graspd::mesh_from_arrays(vertices, nv, faces, nf));
    *out = m.release();
  });
}

graspd_status graspd_mesh_create_from_file(const char* path, double scale, graspd_mesh** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    need(path, "path");
    if (!std::isfinite(scale) || scale == 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "scale must be finite and non-zero");
    auto m = std::make_unique<graspd_mesh>();
    try {
      m->query = std::make_unique<graspd::MeshQuery>(graspd::load_mesh(path, graspd::Vec3::Constant(scale)));
    } catch (const graspd::Error& e) {
      if (e.status() == GRASPD_ERR_IO) throw;
      fail(e.status(), path, ": ", e.what());
    }
    *out = m.release();
  });
}

void graspd_mesh_destroy(graspd_mesh* mesh) { delete mesh; }

graspd_status graspd_mesh_get(const graspd_mesh* mesh, double* vertices, int64_t* nv, int32_t* faces, int64_t* nf) {
  return guard([&] {
    need(mesh, "mesh");
    export_mesh(mesh->query->mesh(), vertices, nv, faces, nf);
  });
}

graspd_status graspd_mesh_signed_distance(const graspd_mesh* mesh, const double* points, int64_t n, double* phi,
                                          double* closest, double* normal, int32_t* face) {
  return mesh_query(mesh, points, n, phi, closest, normal, face, true);
}

graspd_status graspd_mesh_closest(const graspd_mesh* mesh, const double* points, int64_t n, double* dist,
                                  double* closest, double* normal, int32_t* face) {
  return mesh_query(mesh, points, n, dist, closest, normal, face, false);
}

graspd_status graspd_mesh_winding_number(const graspd_mesh* mesh, const double* points, int64_t n, double* w) {
  return guard([&] {
    need(mesh, "mesh");
    const PointBatch call = point_batch(n, {{points, "points", 3, PointIn::kFinite}}, {{w, "w", true}}, kMeshLoop);
    if (n == 0) return;
    const graspd::MeshQuery& Q = *mesh->query;
    call.run([&](int64_t i) { w[i] = Q.winding_number(graspd::load3(points + 3 * i)); });
  });
}

}  // extern "C"
