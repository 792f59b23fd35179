// The only extern "C" definitions of the library. Every entry point runs its body
// inside guard(), which turns any exception into a status and the thread-local
// message; argument checks happen here, before the engine is called.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <exception>
#include <memory>
#include <new>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <string>

#include "common/error.hpp"
#include "common/parallel.hpp"
#include "contact/grasp_metric.hpp"
#include "contact/hand_contact.hpp"
#include "mesh/mass_properties.hpp"
#include "graspd/graspd.h"
#include "kinematics/urdf.hpp"
#include "mesh/mesh_query.hpp"
#include "sdf/grid.hpp"

#include "capi/capi_internal.hpp"

namespace {
using namespace graspd::capi;
using graspd::RegionErrors;
using graspd::fail;

// Two-call mesh export: counts always, arrays when the buffers are given and large enough.
void export_mesh(const graspd::TriMesh& m, double* vertices, int64_t* nv, int32_t* faces, int64_t* nf) {
  need(nv, "nv");
  need(nf, "nf");
  if (vertices) {
    if (*nv < int64_t(m.vertices.size())) fail(GRASPD_ERR_INVALID_ARGUMENT, "vertex buffer too small");
    for (size_t i = 0; i < m.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) vertices[3 * i + k] = m.vertices[i][k];
  }
  if (faces) {
    if (*nf < int64_t(m.faces.size())) fail(GRASPD_ERR_INVALID_ARGUMENT, "face buffer too small");
    for (size_t i = 0; i < m.faces.size(); ++i)
      for (int k = 0; k < 3; ++k) faces[3 * i + k] = m.faces[i][k];
  }
  *nv = int64_t(m.vertices.size());
  *nf = int64_t(m.faces.size());
}

graspd::HandOptions to_options(const graspd_hand_options* o) {
  graspd::HandOptions out;
  if (!o) return out;
  if (o->base_link) out.base_link = o->base_link;
  if (o->geometry != GRASPD_GEOMETRY_COLLISION && o->geometry != GRASPD_GEOMETRY_VISUAL)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "geometry must be GRASPD_GEOMETRY_COLLISION (0) or GRASPD_GEOMETRY_VISUAL (1)");
  out.visual = o->geometry == GRASPD_GEOMETRY_VISUAL;
  if (o->n_points < 0 || o->n_points > 1000000)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "n_points must be in [0, 1000000], got ", o->n_points);
  out.n_points = o->n_points;
  out.seed = o->seed;
  if (o->package_dirs) {
    std::string cur;
    for (const char* c = o->package_dirs;; ++c) {
      if (*c == ':' || *c == ';' || *c == 0) {
        if (!cur.empty()) out.package_dirs.push_back(cur);
        cur.clear();
        if (*c == 0) break;
      } else {
        cur += *c;
      }
    }
  }
  if (o->link_sdf_resolution < 0 || o->link_sdf_resolution == 1 || o->link_sdf_resolution > 256)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "link_sdf_resolution must be 0 (default) or in [2, 256], got ",
         o->link_sdf_resolution);
  if (o->link_sdf_resolution > 0) out.link_sdf_resolution = o->link_sdf_resolution;
  return out;
}

// Reads the URDF (from a file when `path` is given, else the text `xml`) and builds the
// hand; every allocation happens inside guard().
graspd_status create_hand(const char* path, const char* xml, const char* base_dir, const graspd_hand_options* opts,
                          graspd_hand** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    std::string text, dir, source;
    if (path) {
      std::ifstream f(path, std::ios::binary);
      if (!f) fail(GRASPD_ERR_IO, "cannot open URDF file '", path, "'");
      std::ostringstream ss;
      ss << f.rdbuf();
      text = ss.str();
      dir = std::filesystem::absolute(std::filesystem::path(path)).parent_path().string();
      source = path;
    } else {
      need(xml, "urdf_xml");
      text = xml;
      dir = base_dir ? base_dir : "";
      source = "<urdf string>";
    }
    const graspd::HandOptions o = to_options(opts);
    const graspd::UrdfModel urdf = graspd::parse_urdf(text, source);
    auto h = std::make_unique<graspd_hand>();
    h->model = graspd::build_hand(urdf, dir, o);
    *out = h.release();
  });
}

/* Batched loops: one HandWork per thread. */
template <typename Fn>
void batch(int64_t B, const graspd::HandModel& h, Fn fn) {
  batch_work<graspd::HandWork>(B, [&](graspd::HandWork& w) { w.resize(h.num_links()); }, fn);
}

// Validated inputs shared by the calls that evaluate a hand against an object for B
// configurations; `adj` also requires the adjoint outputs.
struct HandObjectCall {
  const graspd::HandModel& h;
  const graspd::SdfGrid& g;
  int64_t B;
};
HandObjectCall hand_object_call(const graspd_hand* hand, const graspd_sdf* sdf, int64_t B, const double* base,
                                const double* q, bool adj, const double* adj_base, const double* adj_q) {
  const graspd::HandModel& h = model_of(hand);
  const graspd::SdfGrid& g = grid_of(sdf);
  need_count(B, "B");
  if (B > 0) {
    check_base(base, B);
    check_q(h, q, B);
    if (adj) {
      need(adj_base, "adj_base");
      if (h.num_dofs() > 0) need(adj_q, "adj_q");
    }
  }
  return HandObjectCall{h, g, B};
}

}  // namespace

graspd::ContactParams graspd::to_params(const graspd_contact_params* p) {
  ContactParams out;
  if (!p) return out;
  const double v[5] = {p->k_n, p->k_f, p->mu, p->alpha, p->r};
  need_finite(v, 5, "contact params");
  if (p->k_n < 0 || p->k_f < 0 || p->mu < 0)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "contact params k_n, k_f and mu must be >= 0");
  if (p->alpha < 0 || p->alpha > 1) fail(GRASPD_ERR_INVALID_ARGUMENT, "alpha must be in [0, 1], got ", p->alpha);
  out.k_n = p->k_n;
  out.k_f = p->k_f;
  out.mu = p->mu;
  out.alpha = p->alpha;
  out.r = p->r;
  return out;
}

namespace graspd::capi {

thread_local std::string t_last_error;



using graspd::fail;

void need(const void* p, const char* name) {
  if (!p) fail(GRASPD_ERR_INVALID_ARGUMENT, name, " must not be NULL");
}

void need_count(int64_t n, const char* name) {
  if (n < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, name, " must be >= 0, got ", n);
}

void need_finite(const double* x, int64_t n, const char* name) {
  for (int64_t i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) fail(GRASPD_ERR_NON_FINITE, name, "[", i, "] is not finite (", x[i], ")");
}

void check_base(const double* base, int64_t B) {
  need(base, "base");
  need_finite(base, 7 * B, "base");
  for (int64_t b = 0; b < B; ++b) {
    const double* qq = base + 7 * b + 3;
    const double n2 = qq[0] * qq[0] + qq[1] * qq[1] + qq[2] * qq[2] + qq[3] * qq[3];
    if (!(n2 > 1e-24))
      fail(GRASPD_ERR_INVALID_ARGUMENT, "base quaternion of configuration ", b, " is zero");
  }
}

void check_q(const graspd::HandModel& h, const double* q, int64_t B) {
  if (h.num_dofs() == 0) return;
  need(q, "q");
  need_finite(q, B * h.num_dofs(), "q");
}

const graspd::SdfGrid& grid_of(const graspd_sdf* s) {
  need(s, "sdf");
  return s->grid;
}

const graspd::HandModel& model_of(const graspd_hand* h) {
  need(h, "hand");
  return *h->model;
}

graspd::SimParams to_sim(const graspd_sim_params* p, int64_t M, const double* initial) {
  need(p, "sim params");
  const double* all[] = {&p->dt, &p->mass, p->com, p->inertia, p->gravity, &p->length};
  const int sizes[] = {1, 1, 3, 9, 3, 1};
  for (int k = 0; k < 6; ++k) need_finite(all[k], sizes[k], "sim params");
  if (!(p->dt > 0) || !(p->mass > 0) || !(p->length >= 0))
    fail(GRASPD_ERR_INVALID_ARGUMENT, "sim params: dt and mass must be positive, length >= 0");
  graspd::SimParams S;
  S.dt = p->dt;
  S.mass = p->mass;
  S.com = graspd::load3(p->com);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) S.inertia(i, j) = p->inertia[3 * i + j];
  if ((S.inertia - S.inertia.transpose()).norm() > 1e-9 * S.inertia.norm() ||
      Eigen::SelfAdjointEigenSolver<graspd::Mat3>(S.inertia).eigenvalues().minCoeff() <= 0)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "sim params: inertia must be symmetric positive definite");
  S.gravity = graspd::load3(p->gravity);
  S.length = p->length;
  need_count(M, "M");
  if (M > 0) {
    need(initial, "initial");
    need_finite(initial, 6 * M, "initial");
  }
  S.initial.assign(initial, initial + 6 * M);
  return S;
}
}  // namespace graspd::capi

extern "C" {

const char* graspd_last_error(void) { return graspd::capi::t_last_error.c_str(); }
int graspd_version(void) { return GRASPD_VERSION_NUMBER; }
const char* graspd_version_string(void) {
#define GRASPD_STR2(x) #x
#define GRASPD_STR(x) GRASPD_STR2(x)
  return GRASPD_STR(GRASPD_VERSION_MAJOR) "." GRASPD_STR(GRASPD_VERSION_MINOR) "." GRASPD_STR(GRASPD_VERSION_PATCH);
}
graspd_status graspd_set_num_threads(int n) {
  return guard([&] {
    if (n < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "number of threads must be >= 0");
    graspd::set_num_threads(n);
  });
}
int graspd_get_num_threads(void) { return graspd::num_threads(); }

/* ---- SDF ---------------------------------------------------------------- */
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
    s->grid = graspd::load_sdf(path);
    *out = s.release();
  });
}

graspd_status graspd_sdf_save(const graspd_sdf* sdf, const char* path) {
  return guard([&] {
    need(path, "path");
    graspd::save_sdf(grid_of(sdf), path);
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
    need_count(n, "n");
    if (n == 0) return;
    need(points, "points");
    need(phi, "phi");
    need_finite(points, 3 * n, "points");
    need_finite(&r, 1, "r");
    const int nt = graspd::num_threads();
#pragma omp parallel for num_threads(nt) schedule(static) if (n > 4096)
    for (int64_t i = 0; i < n; ++i) {
      graspd::Vec3 gr;
      phi[i] = graspd::sdf_eval(g, graspd::Vec3(points[3 * i], points[3 * i + 1], points[3 * i + 2]), gr, nullptr) - r;
      if (grad)
        for (int k = 0; k < 3; ++k) grad[3 * i + k] = gr[k];
    }
  });
}

graspd_status graspd_sdf_query_adj(const graspd_sdf* sdf, const double* points, int64_t n, double r,
                                   double* adj_points, const double* adj_phi, const double* adj_grad) {
  return guard([&] {
    const graspd::SdfGrid& g = grid_of(sdf);
    need_count(n, "n");
    if (n == 0) return;
    need(points, "points");
    need(adj_points, "adj_points");
    need(adj_phi, "adj_phi");
    need_finite(points, 3 * n, "points");
    need_finite(&r, 1, "r");
    const int nt = graspd::num_threads();
#pragma omp parallel for num_threads(nt) schedule(static) if (n > 4096)
    for (int64_t i = 0; i < n; ++i) {
      graspd::Vec3 gr;
      graspd::Mat3 H;
      graspd::sdf_eval(g, graspd::Vec3(points[3 * i], points[3 * i + 1], points[3 * i + 2]), gr, adj_grad ? &H : nullptr);
      graspd::Vec3 a = adj_phi[i] * gr;
      if (adj_grad) a += H * graspd::Vec3(adj_grad[3 * i], adj_grad[3 * i + 1], adj_grad[3 * i + 2]);
      for (int k = 0; k < 3; ++k) adj_points[3 * i + k] += a[k];
    }
  });
}

/* ---- hands -------------------------------------------------------------- */
void graspd_hand_options_default(graspd_hand_options* o) {
  if (!o) return;
  o->base_link = nullptr;
  o->geometry = GRASPD_GEOMETRY_COLLISION;
  o->n_points = 3000;
  o->seed = 0;
  o->package_dirs = nullptr;
  o->link_sdf_resolution = 0;
}

graspd_status graspd_hand_create_from_urdf(const char* urdf_path, const graspd_hand_options* opts,
                                           graspd_hand** out) {
  if (!urdf_path) {
    return guard([&] {
      if (out) *out = nullptr;
      fail(GRASPD_ERR_INVALID_ARGUMENT, "urdf_path must not be NULL");
    });
  }
  return create_hand(urdf_path, nullptr, nullptr, opts, out);
}

graspd_status graspd_hand_create_from_urdf_string(const char* urdf_xml, const char* base_dir,
                                                  const graspd_hand_options* opts, graspd_hand** out) {
  if (!urdf_xml) {
    return guard([&] {
      if (out) *out = nullptr;
      fail(GRASPD_ERR_INVALID_ARGUMENT, "urdf_xml must not be NULL");
    });
  }
  return create_hand(nullptr, urdf_xml, base_dir, opts, out);
}

void graspd_hand_destroy(graspd_hand* hand) { delete hand; }

graspd_status graspd_hand_get_sizes(const graspd_hand* hand, int64_t* num_links, int64_t* num_dofs,
                                    int64_t* num_joints, int64_t* num_points) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    if (num_links) *num_links = h.num_links();
    if (num_dofs) *num_dofs = h.num_dofs();
    if (num_joints) *num_joints = int64_t(h.joints.size());
    if (num_points) *num_points = h.num_points();
  });
}

const char* graspd_hand_name(const graspd_hand* hand) { return hand ? hand->model->name.c_str() : nullptr; }

const char* graspd_hand_link_name(const graspd_hand* hand, int64_t i) {
  if (!hand || i < 0 || i >= hand->model->num_links()) return nullptr;
  return hand->model->link_names[i].c_str();
}

graspd_status graspd_hand_link_parent(const graspd_hand* hand, int64_t i, int64_t* out) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(out, "out");
    if (i < 0 || i >= h.num_links()) fail(GRASPD_ERR_INVALID_ARGUMENT, "link index ", i, " out of range");
    *out = h.link_parent[i];
  });
}

const char* graspd_hand_dof_name(const graspd_hand* hand, int64_t j) {
  if (!hand || j < 0 || j >= hand->model->num_dofs()) return nullptr;
  return hand->model->dof_names[j].c_str();
}

graspd_status graspd_hand_dof_limits(const graspd_hand* hand, double* lower, double* upper) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    for (int j = 0; j < h.num_dofs(); ++j) {
      if (lower) lower[j] = h.dof_lower[j];
      if (upper) upper[j] = h.dof_upper[j];
    }
  });
}

graspd_status graspd_hand_joint_info(const graspd_hand* hand, int64_t i, graspd_joint_info* out) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(out, "out");
    if (i < 0 || i >= int64_t(h.joints.size())) fail(GRASPD_ERR_INVALID_ARGUMENT, "joint index ", i, " out of range");
    const graspd::HandJoint& j = h.joints[i];
    graspd_joint_info info{};
    info.name = j.name.c_str();
    switch (j.type) {
      case graspd::UrdfJoint::Fixed: info.type = GRASPD_JOINT_FIXED; break;
      case graspd::UrdfJoint::Revolute: info.type = GRASPD_JOINT_REVOLUTE; break;
      case graspd::UrdfJoint::Continuous: info.type = GRASPD_JOINT_CONTINUOUS; break;
      case graspd::UrdfJoint::Prismatic: info.type = GRASPD_JOINT_PRISMATIC; break;
    }
    info.child_link = i + 1;
    info.parent_link = h.link_parent[i + 1];
    info.dof = j.dof;
    info.multiplier = j.multiplier;
    info.offset = j.offset;
    info.is_mimic = j.is_mimic ? 1 : 0;
    for (int k = 0; k < 3; ++k) info.axis[k] = j.axis[k];
    info.lower = j.lower;
    info.upper = j.upper;
    *out = info;
  });
}

graspd_status graspd_hand_contact_points(const graspd_hand* hand, double* points, double* normals, int32_t* links) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    for (int i = 0; i < h.num_points(); ++i)
      for (int k = 0; k < 3; ++k) {
        if (points) points[3 * i + k] = h.point_local[i][k];
        if (normals) normals[3 * i + k] = h.point_normal[i][k];
        if (links && k == 0) links[i] = h.point_link[i];
      }
  });
}

graspd_status graspd_hand_link_mesh(const graspd_hand* hand, int64_t link, double* vertices, int64_t* nv,
                                    int32_t* faces, int64_t* nf) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(nv, "nv");
    need(nf, "nf");
    if (link < 0 || link >= h.num_links()) fail(GRASPD_ERR_INVALID_ARGUMENT, "link index ", link, " out of range");
    export_mesh(h.link_mesh[link], vertices, nv, faces, nf);
  });
}

graspd_status graspd_hand_link_shapes(const graspd_hand* hand, int64_t link, graspd_link_shape* shapes, int64_t* n) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(n, "n");
    if (link < 0 || link >= h.num_links()) fail(GRASPD_ERR_INVALID_ARGUMENT, "link index ", link, " out of range");
    const auto& S = h.link_shapes[size_t(link)];
    if (shapes) {
      if (*n < int64_t(S.size()))
        fail(GRASPD_ERR_INVALID_ARGUMENT, "shapes holds ", *n, " entries, link ", link, " has ", S.size());
      for (size_t k = 0; k < S.size(); ++k) {
        const graspd::UrdfGeometry& g = S[k].geometry;
        graspd_link_shape& o = shapes[k];
        o = graspd_link_shape{};
        switch (g.type) {
          case graspd::UrdfGeometry::Box: o.type = GRASPD_SHAPE_BOX; break;
          case graspd::UrdfGeometry::Cylinder: o.type = GRASPD_SHAPE_CYLINDER; break;
          case graspd::UrdfGeometry::Sphere: o.type = GRASPD_SHAPE_SPHERE; break;
          case graspd::UrdfGeometry::Mesh: o.type = GRASPD_SHAPE_MESH; break;
        }
        for (int c = 0; c < 3; ++c) o.size[c] = g.size[c], o.scale[c] = g.scale[c];
        o.radius = g.radius;
        o.length = g.length;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) o.pose[4 * r + c] = g.origin.R(r, c);
          o.pose[4 * r + 3] = g.origin.p[r];
        }
        o.pose[15] = 1;
        o.face_begin = S[k].face_begin, o.face_end = S[k].face_end;
        o.vertex_begin = S[k].vertex_begin, o.vertex_end = S[k].vertex_end;
      }
    }
    *n = int64_t(S.size());
  });
}

graspd_status graspd_hand_link_poses(const graspd_hand* hand, int64_t B, const double* base, const double* q,
                                     double* poses) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need_count(B, "B");
    if (B == 0) return;
    check_base(base, B);
    check_q(h, q, B);
    need(poses, "poses");
    const int nl = h.num_links(), nd = h.num_dofs();
    batch(B, h, [&](int64_t b, graspd::HandWork& w) {
      graspd::fk_link_poses(h, base + 7 * b, q ? q + nd * b : nullptr, w.poses.data());
      for (int l = 0; l < nl; ++l) {
        double* T = poses + (b * nl + l) * 16;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) T[4 * r + c] = w.poses[l].R(r, c);
          T[4 * r + 3] = w.poses[l].p[r];
        }
        T[12] = T[13] = T[14] = 0;
        T[15] = 1;
      }
    });
  });
}

graspd_status graspd_hand_link_poses_adj(const graspd_hand* hand, int64_t B, const double* base, const double* q,
                                         double* adj_base, double* adj_q, const double* adj_poses) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need_count(B, "B");
    if (B == 0) return;
    check_base(base, B);
    check_q(h, q, B);
    need(adj_base, "adj_base");
    if (h.num_dofs() > 0) need(adj_q, "adj_q");
    need(adj_poses, "adj_poses");
    const int nl = h.num_links(), nd = h.num_dofs();
    batch(B, h, [&](int64_t b, graspd::HandWork& w) {
      graspd::fk_link_poses(h, base + 7 * b, q ? q + nd * b : nullptr, w.poses.data());
      for (int l = 0; l < nl; ++l) {
        const double* G = adj_poses + (b * nl + l) * 16;
        graspd::Mat3 GR;
        graspd::Vec3 Gp;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) GR(r, c) = G[4 * r + c];
          Gp[r] = G[4 * r + 3];
        }
        w.F[l] = Gp;
        w.M[l] = graspd::rotation_adjoint_axial(w.poses[l].R, GR) + w.poses[l].p.cross(Gp);
      }
      graspd::adj_fk_link_poses(h, base + 7 * b, q ? q + nd * b : nullptr, w.poses.data(), w.F.data(), w.M.data(),
                                adj_base + 7 * b, adj_q ? adj_q + nd * b : nullptr);
    });
  });
}

graspd_status graspd_hand_points_world(const graspd_hand* hand, int64_t B, const double* base, const double* q,
                                       double* points, double* normals) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need_count(B, "B");
    if (B == 0) return;
    check_base(base, B);
    check_q(h, q, B);
    need(points, "points");
    const int np = h.num_points(), nd = h.num_dofs();
    batch(B, h, [&](int64_t b, graspd::HandWork& w) {
      graspd::fk_link_poses(h, base + 7 * b, q ? q + nd * b : nullptr, w.poses.data());
      for (int i = 0; i < np; ++i) {
        const graspd::Pose& T = w.poses[h.point_link[i]];
        graspd::store3(points + 3 * (b * np + i), T.apply(h.point_local[i]));
        if (normals) graspd::store3(normals + 3 * (b * np + i), T.R * h.point_normal[i]);
      }
    });
  });
}

graspd_status graspd_hand_points_world_adj(const graspd_hand* hand, int64_t B, const double* base, const double* q,
                                           double* adj_base, double* adj_q, const double* adj_points,
                                           const double* adj_normals) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need_count(B, "B");
    if (B == 0) return;
    check_base(base, B);
    check_q(h, q, B);
    need(adj_base, "adj_base");
    if (h.num_dofs() > 0) need(adj_q, "adj_q");
    need(adj_points, "adj_points");
    const int np = h.num_points(), nd = h.num_dofs();
    batch(B, h, [&](int64_t b, graspd::HandWork& w) {
      graspd::fk_link_poses(h, base + 7 * b, q ? q + nd * b : nullptr, w.poses.data());
      for (int l = 0; l < h.num_links(); ++l) w.F[l] = w.M[l] = graspd::Vec3::Zero();
      for (int i = 0; i < np; ++i) {
        const int l = h.point_link[i];
        const graspd::Pose& T = w.poses[l];
        const graspd::Vec3 x = T.apply(h.point_local[i]);
        graspd::accumulate_point_adjoint(x, graspd::load3(adj_points + 3 * (b * np + i)),
                                         w.F[l], w.M[l]);
        if (adj_normals)
          graspd::accumulate_direction_adjoint(T.R * h.point_normal[i],
                                               graspd::load3(adj_normals + 3 * (b * np + i)),
                                               w.M[l]);
      }
      graspd::adj_fk_link_poses(h, base + 7 * b, q ? q + nd * b : nullptr, w.poses.data(), w.F.data(), w.M.data(),
                                adj_base + 7 * b, adj_q ? adj_q + nd * b : nullptr);
    });
  });
}

/* ---- contact ------------------------------------------------------------ */
void graspd_contact_params_default(graspd_contact_params* p) {
  if (!p) return;
  p->k_n = 1e6;
  p->k_f = 1e8;
  p->mu = 0.8;
  p->alpha = 0.1;
  p->r = 0;
}

graspd_status graspd_contact_forces(const graspd_sdf* sdf, const graspd_contact_params* params,
                                    const double* points, const double* velocities, int64_t n, double* forces,
                                    double* phi) {
  return guard([&] {
    const graspd::SdfGrid& g = grid_of(sdf);
    const graspd::ContactParams P = graspd::to_params(params);
    need_count(n, "n");
    if (n == 0) return;
    need(points, "points");
    need(forces, "forces");
    need_finite(points, 3 * n, "points");
    if (velocities) need_finite(velocities, 3 * n, "velocities");
    const int nt = graspd::num_threads();
#pragma omp parallel for num_threads(nt) schedule(static) if (n > 4096)
    for (int64_t i = 0; i < n; ++i) {
      const graspd::Vec3 x(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      const graspd::Vec3 v = velocities ? graspd::Vec3(velocities[3 * i], velocities[3 * i + 1], velocities[3 * i + 2])
                                        : graspd::Vec3::Zero();
      double d;
      graspd::store3(forces + 3 * i, graspd::contact_force(g, P, x, v, &d));
      if (phi) phi[i] = d;
    }
  });
}

graspd_status graspd_contact_forces_adj(const graspd_sdf* sdf, const graspd_contact_params* params,
                                        const double* points, const double* velocities, int64_t n,
                                        double* adj_points, double* adj_velocities, const double* adj_forces) {
  return guard([&] {
    const graspd::SdfGrid& g = grid_of(sdf);
    const graspd::ContactParams P = graspd::to_params(params);
    need_count(n, "n");
    if (n == 0) return;
    need(points, "points");
    need(adj_forces, "adj_forces");
    need_finite(points, 3 * n, "points");
    if (velocities) need_finite(velocities, 3 * n, "velocities");
    const int nt = graspd::num_threads();
#pragma omp parallel for num_threads(nt) schedule(static) if (n > 4096)
    for (int64_t i = 0; i < n; ++i) {
      const graspd::Vec3 x(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      const graspd::Vec3 v = velocities ? graspd::Vec3(velocities[3 * i], velocities[3 * i + 1], velocities[3 * i + 2])
                                        : graspd::Vec3::Zero();
      graspd::Vec3 ax = graspd::Vec3::Zero(), av = graspd::Vec3::Zero();
      graspd::adj_contact_force(g, P, x, v, ax, &av, graspd::load3(adj_forces + 3 * i));
      if (adj_points)
        for (int k = 0; k < 3; ++k) adj_points[3 * i + k] += ax[k];
      if (adj_velocities)
        for (int k = 0; k < 3; ++k) adj_velocities[3 * i + k] += av[k];
    }
  });
}

graspd_status graspd_wrench(const double* points, const double* forces, int64_t n, const double* center,
                            double* wrench) {
  return guard([&] {
    need_count(n, "n");
    need(wrench, "wrench");
    if (n > 0) {
      need(points, "points");
      need(forces, "forces");
    }
    const graspd::Vec3 c = center ? graspd::Vec3(center[0], center[1], center[2]) : graspd::Vec3::Zero();
    graspd::Vec3 F = graspd::Vec3::Zero(), T = graspd::Vec3::Zero();
    for (int64_t i = 0; i < n; ++i) {
      const graspd::Vec3 x(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      const graspd::Vec3 f(forces[3 * i], forces[3 * i + 1], forces[3 * i + 2]);
      F += f;
      T += (x - c).cross(f);
    }
    for (int k = 0; k < 3; ++k) {
      wrench[k] = F[k];
      wrench[3 + k] = T[k];
    }
  });
}

graspd_status graspd_wrench_adj(const double* points, const double* forces, int64_t n, const double* center,
                                double* adj_points, double* adj_forces, const double* adj_wrench) {
  return guard([&] {
    need_count(n, "n");
    need(adj_wrench, "adj_wrench");
    if (n > 0) {
      need(points, "points");
      need(forces, "forces");
    }
    const graspd::Vec3 c = center ? graspd::Vec3(center[0], center[1], center[2]) : graspd::Vec3::Zero();
    const graspd::Vec3 aF(adj_wrench[0], adj_wrench[1], adj_wrench[2]), aT(adj_wrench[3], adj_wrench[4], adj_wrench[5]);
    for (int64_t i = 0; i < n; ++i) {
      const graspd::Vec3 x(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      const graspd::Vec3 f(forces[3 * i], forces[3 * i + 1], forces[3 * i + 2]);
      const graspd::Vec3 gf = aF + aT.cross(x - c), gx = f.cross(aT);
      for (int k = 0; k < 3; ++k) {
        if (adj_forces) adj_forces[3 * i + k] += gf[k];
        if (adj_points) adj_points[3 * i + k] += gx[k];
      }
    }
  });
}

graspd_status graspd_hand_contact(const graspd_hand* hand, const graspd_sdf* sdf, const graspd_contact_params* params,
                                  int64_t B, const double* base, const double* q, const double* twist, double* forces,
                                  double* wrench, double* phi) {
  return guard([&] {
    const HandObjectCall call = hand_object_call(hand, sdf, B, base, q, false, nullptr, nullptr);
    const graspd::HandModel& h = call.h;
    const graspd::SdfGrid& g = call.g;
    const graspd::ContactParams P = graspd::to_params(params);
    if (call.B == 0) return;
    if (twist) need_finite(twist, 6 * B, "twist");
    const int np = h.num_points(), nd = h.num_dofs();
    batch(B, h, [&](int64_t b, graspd::HandWork& w) {
      graspd::hand_contact(h, g, P, base + 7 * b, q ? q + nd * b : nullptr, twist ? twist + 6 * b : nullptr,
                           forces ? forces + 3 * np * b : nullptr, wrench ? wrench + 6 * b : nullptr,
                           phi ? phi + np * b : nullptr, w);
    });
  });
}

graspd_status graspd_hand_contact_adj(const graspd_hand* hand, const graspd_sdf* sdf,
                                      const graspd_contact_params* params, int64_t B, const double* base,
                                      const double* q, const double* twist, double* adj_base, double* adj_q,
                                      const double* adj_forces, const double* adj_wrench, double* forces_out) {
  return guard([&] {
    const HandObjectCall call = hand_object_call(hand, sdf, B, base, q, true, adj_base, adj_q);
    const graspd::HandModel& h = call.h;
    const graspd::SdfGrid& g = call.g;
    const graspd::ContactParams P = graspd::to_params(params);
    if (call.B == 0) return;
    if (twist) need_finite(twist, 6 * B, "twist");
    const int np = h.num_points(), nd = h.num_dofs();
    batch(B, h, [&](int64_t b, graspd::HandWork& w) {
      graspd::adj_hand_contact(h, g, P, base + 7 * b, q ? q + nd * b : nullptr, twist ? twist + 6 * b : nullptr,
                               adj_base + 7 * b, adj_q ? adj_q + nd * b : nullptr,
                               adj_forces ? adj_forces + 3 * np * b : nullptr, adj_wrench ? adj_wrench + 6 * b : nullptr,
                               forces_out ? forces_out + 3 * np * b : nullptr, w);
    });
  });
}

graspd_status graspd_hand_self_collision(const graspd_hand* hand, double k_n, int64_t B, const double* base,
                                         const double* q, double* energy) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need_count(B, "B");
    need_finite(&k_n, 1, "k_n");
    if (B == 0) return;
    check_base(base, B);
    check_q(h, q, B);
    need(energy, "energy");
    const int nd = h.num_dofs();
    batch(B, h, [&](int64_t b, graspd::HandWork& w) {
      energy[b] = graspd::hand_self_collision(h, k_n, base + 7 * b, q ? q + nd * b : nullptr, w);
    });
  });
}

graspd_status graspd_hand_self_collision_adj(const graspd_hand* hand, double k_n, int64_t B, const double* base,
                                             const double* q, double* adj_base, double* adj_q,
                                             const double* adj_energy) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need_count(B, "B");
    need_finite(&k_n, 1, "k_n");
    if (B == 0) return;
    check_base(base, B);
    check_q(h, q, B);
    need(adj_base, "adj_base");
    if (h.num_dofs() > 0) need(adj_q, "adj_q");
    need(adj_energy, "adj_energy");
    const int nd = h.num_dofs();
    batch(B, h, [&](int64_t b, graspd::HandWork& w) {
      graspd::adj_hand_self_collision(h, k_n, base + 7 * b, q ? q + nd * b : nullptr, adj_base + 7 * b,
                                      adj_q ? adj_q + nd * b : nullptr, adj_energy[b], w);
    });
  });
}

graspd_status graspd_hand_collision_pairs(const graspd_hand* hand, int64_t* npairs, int32_t* pairs) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(npairs, "npairs");
    *npairs = int64_t(h.collision_pairs.size());
    if (pairs)
      for (size_t i = 0; i < h.collision_pairs.size(); ++i) {
        pairs[2 * i] = h.collision_pairs[i].first;
        pairs[2 * i + 1] = h.collision_pairs[i].second;
      }
  });
}

/* ---- exact mesh queries -------------------------------------------------- */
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

namespace {
graspd_status mesh_query(const graspd_mesh* mesh, const double* points, int64_t n, double* phi, double* closest,
                         double* normal, int32_t* face, bool signed_) {
  return guard([&] {
    need(mesh, "mesh");
    need_count(n, "n");
    if (n == 0) return;
    need(points, "points");
    need(phi, signed_ ? "phi" : "dist");
    need_finite(points, 3 * n, "points");
    const graspd::MeshQuery& Q = *mesh->query;
    const int nt = graspd::num_threads();
#pragma omp parallel for num_threads(nt) schedule(dynamic, 256)
    for (int64_t i = 0; i < n; ++i) {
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
    }
  });
}
}  // namespace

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
    need_count(n, "n");
    if (n == 0) return;
    need(points, "points");
    need(w, "w");
    need_finite(points, 3 * n, "points");
    const graspd::MeshQuery& Q = *mesh->query;
    const int nt = graspd::num_threads();
#pragma omp parallel for num_threads(nt) schedule(dynamic, 256)
    for (int64_t i = 0; i < n; ++i) w[i] = Q.winding_number(graspd::load3(points + 3 * i));
  });
}

/* ---- object dynamics and the simulation metric ----------------------------- */
graspd_status graspd_sdf_mass_properties(const graspd_sdf* sdf, double density, graspd_mass_properties* out) {
  return guard([&] {
    need(sdf, "sdf");
    need(out, "out");
    if (sdf->mesh.faces.empty())
      fail(GRASPD_ERR_INVALID_ARGUMENT, "this grid was loaded from a file and has no mesh for mass properties");
    const graspd::MassProperties mp = graspd::mass_properties(sdf->mesh, density);
    graspd_mass_properties r{};
    r.volume = mp.volume;
    r.mass = mp.mass;
    for (int i = 0; i < 3; ++i) {
      r.com[i] = mp.com[i];
      for (int j = 0; j < 3; ++j) r.inertia[3 * i + j] = mp.inertia(i, j);
    }
    *out = r;
  });
}

void graspd_sim_params_default(graspd_sim_params* p) {
  if (!p) return;
  *p = graspd_sim_params{};
  p->dt = 1e-5;
  p->mass = 0.1;
  for (int i = 0; i < 3; ++i) p->inertia[4 * i] = 1e-4;
  p->length = 0.05;
}

graspd_status graspd_sim_params_of_object(const graspd_sdf* sdf, double mass, graspd_sim_params* p, int* used_box) {
  return guard([&] {
    need(sdf, "sdf");
    need(p, "p");
    if (!(mass > 0) || !std::isfinite(mass)) fail(GRASPD_ERR_INVALID_ARGUMENT, "mass must be > 0, got ", mass);
    bool box = sdf->mesh.faces.empty();
    graspd::MassProperties mp{};
    if (!box) {
      try {
        mp = graspd::mass_properties(sdf->mesh, 1000.0);
        box = !(mp.mass > 0);
      } catch (const graspd::Error& e) {
        if (e.status() != GRASPD_ERR_INVALID_MESH) throw;
        box = true;  // open or inconsistently wound: no volume to integrate
      }
    }
    graspd_sim_params r = *p;
    r.mass = mass;
    for (int k = 0; k < 9; ++k) r.inertia[k] = 0;
    if (!box) {
      for (int i = 0; i < 3; ++i) {
        r.com[i] = mp.com[i];
        for (int j = 0; j < 3; ++j) r.inertia[3 * i + j] = mp.inertia(i, j) * (mass / mp.mass);
      }
    } else {
      const graspd::SdfGrid& g = sdf->grid;
      double e[3];
      for (int k = 0; k < 3; ++k) {
        r.com[k] = 0.5 * (g.bbox_min[k] + g.bbox_max[k]);
        e[k] = g.bbox_max[k] - g.bbox_min[k];
      }
      r.inertia[0] = mass / 12 * (e[1] * e[1] + e[2] * e[2]);
      r.inertia[4] = mass / 12 * (e[0] * e[0] + e[2] * e[2]);
      r.inertia[8] = mass / 12 * (e[0] * e[0] + e[1] * e[1]);
    }
    r.length = std::sqrt((r.inertia[0] + r.inertia[4] + r.inertia[8]) / (2 * mass));
    *p = r;
    if (used_box) *used_box = box ? 1 : 0;
  });
}

graspd_status graspd_grasp_metric(const graspd_hand* hand, const graspd_sdf* sdf, const graspd_contact_params* contact,
                                  const graspd_sim_params* sim, int64_t M, const double* initial, int64_t B,
                                  const double* base, const double* q, double* L, double* per_sim) {
  return guard([&] {
    const HandObjectCall call = hand_object_call(hand, sdf, B, base, q, false, nullptr, nullptr);
    const graspd::HandModel& h = call.h;
    const graspd::SdfGrid& g = call.g;
    const graspd::ContactParams P = graspd::to_params(contact);
    const graspd::SimParams S = to_sim(sim, M, initial);
    if (call.B == 0) return;
    need(L, "L");
    const int nd = h.num_dofs();
    batch(B, h, [&](int64_t b, graspd::HandWork& w) {
      L[b] = graspd::grasp_metric(h, g, P, S, base + 7 * b, q ? q + nd * b : nullptr, per_sim ? per_sim + M * b : nullptr, w);
    });
  });
}

graspd_status graspd_grasp_metric_adj(const graspd_hand* hand, const graspd_sdf* sdf,
                                      const graspd_contact_params* contact, const graspd_sim_params* sim, int64_t M,
                                      const double* initial, int64_t B, const double* base, const double* q,
                                      double* adj_base, double* adj_q, const double* adj_L) {
  return guard([&] {
    const HandObjectCall call = hand_object_call(hand, sdf, B, base, q, true, adj_base, adj_q);
    const graspd::HandModel& h = call.h;
    const graspd::SdfGrid& g = call.g;
    const graspd::ContactParams P = graspd::to_params(contact);
    const graspd::SimParams S = to_sim(sim, M, initial);
    if (call.B == 0) return;
    need(adj_L, "adj_L");
    need_finite(adj_L, B, "adj_L");
    const int nd = h.num_dofs();
    batch(B, h, [&](int64_t b, graspd::HandWork& w) {
      graspd::adj_grasp_metric(h, g, P, S, base + 7 * b, q ? q + nd * b : nullptr, adj_base + 7 * b,
                               adj_q ? adj_q + nd * b : nullptr, adj_L[b], w);
    });
  });
}

}  // extern "C"
