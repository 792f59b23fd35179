// The C ABI's shared pieces: the thread-local message, the argument checks every domain
// uses (capi_internal.hpp), the batch validator, and the version and thread functions.
// The domains' entry points live in capi_sdf, capi_hand, capi_kinematics, capi_contact,
// capi_mesh, capi_dynamics (and capi_synth, capi_fusion); every one runs its body inside
// guard(), so no exception crosses the boundary.
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "capi/capi_internal.hpp"
#include "common/error.hpp"
#include "common/parallel.hpp"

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

void need_capacity(const void* p, int64_t capacity, int64_t needed, const char* name, const char* shape) {
  if (p && capacity < needed)
    fail(GRASPD_ERR_INVALID_ARGUMENT, name, " holds ", capacity, " elements (", name, "_capacity), ", needed,
         " needed (", shape, ")");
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

HandBatch hand_batch(const graspd_hand* hand, int64_t B, const double* base, const double* q,
                     std::initializer_list<BatchOut> outputs) {
  const graspd::HandModel& h = model_of(hand);
  need_count(B, "B");
  if (B > 0) {
    check_base(base, B);
    check_q(h, q, B);
    for (const BatchOut& o : outputs) {
      if (o.required) need(o.p, o.name);
      if (o.shape) {
        const std::string shape = "B = " + std::to_string(B) + " x " + o.shape;
        need_capacity(o.p, o.capacity, B * o.per, o.name, shape.c_str());
      }
    }
  }
  return HandBatch{h, B, base, h.num_dofs() > 0 ? q : nullptr};
}

PointBatch point_batch(int64_t n, std::initializer_list<PointIn> inputs, std::initializer_list<PointOut> outputs,
                       PointLoop loop) {
  need_count(n, "n");
  if (n > 0) {
    for (const PointIn& a : inputs)
      if (a.check == PointIn::kFinite) need(a.p, a.name);
    for (const PointOut& o : outputs)
      if (o.required) need(o.p, o.name);
    for (const PointIn& a : inputs)
      if (a.check == PointIn::kRequired) need(a.p, a.name);
    for (const PointIn& a : inputs)
      if (a.check != PointIn::kRequired && a.p) need_finite(a.p, a.per > 0 ? a.per * n : 1, a.name);
  }
  return PointBatch{n, loop};
}

void export_mesh(const graspd::TriMesh& m, double* vertices, int64_t* nv, int32_t* faces, int64_t* nf) {
  need(nv, "nv");
  need(nf, "nf");
  const int64_t nverts = int64_t(m.vertices.size()), nfaces = int64_t(m.faces.size());
  // Both capacities first: a short one leaves every output (*nv, *nf included) untouched.
  if (vertices && *nv < nverts)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "vertices holds ", *nv, " rows (*nv, rows of 3 doubles), ", nverts,
         " needed (vertex buffer too small)");
  if (faces && *nf < nfaces)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "faces holds ", *nf, " rows (*nf, rows of 3 int32s), ", nfaces,
         " needed (face buffer too small)");
  if (vertices)
    for (size_t i = 0; i < m.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) vertices[3 * i + k] = m.vertices[i][k];
  if (faces)
    for (size_t i = 0; i < m.faces.size(); ++i)
      for (int k = 0; k < 3; ++k) faces[3 * i + k] = m.faces[i][k];
  *nv = nverts;
  *nf = nfaces;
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

using namespace graspd::capi;

extern "C" {

const char* graspd_last_error(void) { return t_last_error.c_str(); }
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

}  // extern "C"
