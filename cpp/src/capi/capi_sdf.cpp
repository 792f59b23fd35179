// C ABI of object signed distance grids: creation, files, information and queries.
#include <cmath>
#include <cstring>
#include <memory>

#include "capi/capi_internal.hpp"
#include "common/parallel.hpp"
#include "sdf/grid.hpp"

using namespace graspd::capi;
using graspd::fail;

namespace {
// Grid lookups are cheap and even: static schedule, in parallel above 4096 points.
constexpr PointLoop kSdfLoop{0, 4096};
}  // namespace

extern "C" {

graspd_status graspd_sdf_create_from_arrays(const double* vertices, int64_t nv, const int32_t* faces,
                                            int64_t nf, int64_t resolution, double padding,
                                            graspd_sdf** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    need_count(nv, "nv");
    need_count(nf, "nf");
    const graspd::TriMesh m = graspd::mesh_from_arrays(vertices, nv, faces, nf);
    auto s = std::make_unique<graspd_sdf>();
    s->grid = graspd::build_sdf(m, resolution, padding);
    s->mesh = m;
    *out = s.release();
  });
}

graspd_status graspd_sdf_create_from_file(const char* path, double scale, int64_t resolution,
                                          double padding, graspd_sdf** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    need(path, "path");
    if (!std::isfinite(scale) || scale == 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "scale must be finite and non-zero");
    const graspd::TriMesh m = graspd::load_mesh(path, graspd::Vec3::Constant(scale));
    auto s = std::make_unique<graspd_sdf>();
    try {
      s->grid = graspd::build_sdf(m, resolution, padding);
    } catch (const graspd::Error& e) {
      fail(e.status(), path, ": ", e.what());
    }
    s->mesh = m;
    *out = s.release();
  });
}

graspd_status graspd_sdf_load(const char* path, graspd_sdf** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    need(path, "path");
    auto s = std::make_unique<graspd_sdf>();
    s->grid = graspd::load_sdf(path, &s->mesh);
    *out = s.release();
  });
}

graspd_status graspd_sdf_save(const graspd_sdf* sdf, const char* path) {
  return guard([&] {
    need(path, "path");
    const graspd::SdfGrid& g = grid_of(sdf);  // checks sdf
    graspd::save_sdf(g, sdf->mesh, path);
  });
}

void graspd_sdf_destroy(graspd_sdf* sdf) { delete sdf; }

graspd_status graspd_sdf_get_info(const graspd_sdf* sdf, graspd_sdf_info* out) {
  return guard([&] {
    const graspd::SdfGrid& g = grid_of(sdf);
    need(out, "out");
    graspd_sdf_info info{};
    for (int k = 0; k < 3; ++k) {
      info.dims[k] = g.dims[k];
      info.origin[k] = g.origin[k];
      info.bbox_min[k] = g.bbox_min[k];
      info.bbox_max[k] = g.bbox_max[k];
    }
    info.spacing = g.h;
    info.num_vertices = g.num_vertices;
    info.num_faces = g.num_faces;
    info.unreliable_line_fraction = g.unreliable_line_fraction;
    info.min_value = INFINITY;
    info.max_value = -INFINITY;
    for (float v : g.values) {
      info.min_value = std::min<double>(info.min_value, v);
      info.max_value = std::max<double>(info.max_value, v);
    }
    *out = info;
  });
}

graspd_status graspd_sdf_get_mesh(const graspd_sdf* sdf, double* vertices, int64_t* nv, int32_t* faces,
                                  int64_t* nf) {
  return guard([&] {
    need(sdf, "sdf");
    export_mesh(sdf->mesh, vertices, nv, faces, nf);
  });
}

graspd_status graspd_sdf_get_values(const graspd_sdf* sdf, float* out, int64_t count) {
  return guard([&] {
    const graspd::SdfGrid& g = grid_of(sdf);
    need(out, "out");
    if (count != int64_t(g.values.size()))
      fail(GRASPD_ERR_INVALID_ARGUMENT, "count must be ", g.values.size(), ", got ", count);
    std::memcpy(out, g.values.data(), g.values.size() * sizeof(float));
  });
}

graspd_status graspd_sdf_query(const graspd_sdf* sdf, const double* points, int64_t n, double r,
                               double* phi, double* grad) {
  return guard([&] {
    const graspd::SdfGrid& g = grid_of(sdf);
    const PointBatch call = point_batch(n, {{points, "points", 3, PointIn::kFinite}, {&r, "r", 0, PointIn::kFinite}},
                                        {{phi, "phi", true}, {grad, "grad", false}}, kSdfLoop);
    if (n == 0) return;
    call.run([&](int64_t i) {
      graspd::Vec3 gr;
      phi[i] = graspd::sdf_eval(g, graspd::Vec3(points[3 * i], points[3 * i + 1], points[3 * i + 2]), gr, nullptr) - r;
      if (grad)
        for (int k = 0; k < 3; ++k) grad[3 * i + k] = gr[k];
    });
  });
}

graspd_status graspd_sdf_query_adj(const graspd_sdf* sdf, const double* points, int64_t n, double r,
                                   double* adj_points, const double* adj_phi, const double* adj_grad) {
  return guard([&] {
    const graspd::SdfGrid& g = grid_of(sdf);
    const PointBatch call = point_batch(n,
                                        {{points, "points", 3, PointIn::kFinite},
                                         {&r, "r", 0, PointIn::kFinite},
                                         {adj_phi, "adj_phi", 1, PointIn::kRequired}},
                                        {{adj_points, "adj_points", true}}, kSdfLoop);
    if (n == 0) return;
    call.run([&](int64_t i) {
      graspd::Vec3 gr;
      graspd::Mat3 H;
      graspd::sdf_eval(g, graspd::Vec3(points[3 * i], points[3 * i + 1], points[3 * i + 2]), gr, adj_grad ? &H : nullptr);
      graspd::Vec3 a = adj_phi[i] * gr;
      if (adj_grad) a += H * graspd::Vec3(adj_grad[3 * i], adj_grad[3 * i + 1], adj_grad[3 * i + 2]);
      for (int k = 0; k < 3; ++k) adj_points[3 * i + k] += a[k];
    });
  });
}

}  // extern "C"
