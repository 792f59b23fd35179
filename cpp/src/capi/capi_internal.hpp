// Shared by the C ABI translation units: the opaque handle types and the argument
// checks. Nothing here is exported (cmake/graspd.map keeps only graspd_*).
#pragma once
#include <initializer_list>
#include <memory>
#include <string>

#include "common/error.hpp"
#include "common/parallel.hpp"
#include "contact/grasp_metric.hpp"
#include "contact/hand_contact.hpp"
#include "graspd/graspd.h"
#include "kinematics/hand_model.hpp"
#include "mesh/mesh_query.hpp"
#include "sdf/grid.hpp"

struct graspd_sdf {
  graspd::SdfGrid grid;
  graspd::TriMesh mesh;  // source mesh (empty for loaded grids)
};

struct graspd_mesh {
  std::unique_ptr<graspd::MeshQuery> query;
};

struct graspd_hand {
  std::unique_ptr<graspd::HandModel> model;
};

namespace graspd::capi {

extern thread_local std::string t_last_error;

// Runs body; any exception becomes a status and the thread-local message.
template <typename Body>
graspd_status guard(Body&& body) {
  try {
    t_last_error.clear();
    body();
    return GRASPD_OK;
  } catch (const graspd::Error& e) {
    t_last_error = e.what();
    return e.status();
  } catch (const std::bad_alloc&) {
    t_last_error = "out of memory";
    return GRASPD_ERR_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    t_last_error = std::string("internal error: ") + e.what();
    return GRASPD_ERR_INTERNAL;
  } catch (...) {
    t_last_error = "internal error: unknown exception";
    return GRASPD_ERR_INTERNAL;
  }
}

void need(const void* p, const char* name);
void need_count(int64_t n, const char* name);
void need_finite(const double* x, int64_t n, const char* name);
void check_base(const double* base, int64_t B);
void check_q(const graspd::HandModel& h, const double* q, int64_t B);
const graspd::SdfGrid& grid_of(const graspd_sdf* s);
const graspd::HandModel& model_of(const graspd_hand* h);
graspd::SimParams to_sim(const graspd_sim_params* p, int64_t M, const double* initial);

// B independent calls fn(b, work) in an OpenMP region, one Work per thread, set up by
// init(work); an exception inside (bad_alloc, ...) cannot cross the region, so the first
// one is kept and rethrown after it.
template <typename Work, typename Init, typename Fn>
void batch_work(int64_t B, Init init, Fn fn) {
  const int nt = graspd::num_threads();
  graspd::RegionErrors errors;
#pragma omp parallel num_threads(nt) if (B > 1)
  {
    Work w;
    errors.run([&] { init(w); });
#pragma omp for schedule(dynamic, 1)
    for (int64_t b = 0; b < B; ++b) errors.run([&] { fn(b, w); });
  }
  errors.rethrow();
}

// An array of a call over n points: `per` doubles per point (0: one value whatever n, a
// scalar argument such as r). kFinite: required and checked finite; kFiniteOrNull: may be
// NULL, checked finite when given; kRequired: required, not checked (incoming adjoints).
struct PointIn {
  enum Check { kFinite, kFiniteOrNull, kRequired };
  const double* p;
  const char* name;
  int64_t per;
  Check check;
};
// An output of a call over n points, sized as the points are (n or n x 3): no capacity.
struct PointOut {
  const void* p;
  const char* name;
  bool required;  // NULL refused
};
// How the per-point loop is spread over OpenMP threads: schedule(static) or
// schedule(dynamic, chunk) (chunk > 0), in parallel only when n > min_parallel.
struct PointLoop {
  int64_t chunk = 0;         // 0: static
  int64_t min_parallel = 0;  // serial up to this many points
};

// The validated call over n points, and its OpenMP loop.
struct PointBatch {
  int64_t n;
  PointLoop loop;
  // fn(i) for every point i in [0, n); an exception inside is kept and rethrown after the
  // region (see batch_work).
  template <typename Fn>
  void run(Fn fn) const;
};

// The one validator of per-point calls: n >= 0; when n > 0 also the required arrays not NULL
// in Warp's order (the kFinite / kFiniteOrNull inputs, then the outputs, then the kRequired
// incoming adjoints, each in list order), then the inputs' finiteness in list order. Callers
// return early when n == 0.
PointBatch point_batch(int64_t n, std::initializer_list<PointIn> inputs, std::initializer_list<PointOut> outputs,
                       PointLoop loop);

template <typename Fn>
void PointBatch::run(Fn fn) const {
  const int nt = graspd::num_threads();
  const bool par = n > loop.min_parallel;
  graspd::RegionErrors errors;
  if (loop.chunk > 0) {
    const int64_t chunk = loop.chunk;
#pragma omp parallel for num_threads(nt) schedule(dynamic, chunk) if (par)
    for (int64_t i = 0; i < n; ++i) errors.run([&] { fn(i); });
  } else {
#pragma omp parallel for num_threads(nt) schedule(static) if (par)
    for (int64_t i = 0; i < n; ++i) errors.run([&] { fn(i); });
  }
  errors.rethrow();
}

// A caller's buffer of `capacity` elements (doubles, int32s: numpy's .size) must hold
// `needed`; `shape` says how needed is counted (e.g. "num_links x 16"). A NULL buffer is not
// checked (the callers that require it say so first).
void need_capacity(const void* p, int64_t capacity, int64_t needed, const char* name, const char* shape);

// Two-call mesh export: counts always, arrays when the buffers are given and large enough.
void export_mesh(const graspd::TriMesh& m, double* vertices, int64_t* nv, int32_t* faces, int64_t* nf);

// An output of a call over B hand configurations. `shape` (per configuration, e.g.
// "num_links x 16") set: the buffer carries its capacity, checked against B * per elements;
// shape NULL: it is sized like an input of the call (adj_base like base, adj_q like q).
struct BatchOut {
  const void* p;
  const char* name;
  bool required;                // NULL refused
  int64_t per = 0;              // elements per configuration (with shape)
  int64_t capacity = 0;         // elements the caller's buffer holds (with shape)
  const char* shape = nullptr;  // per-configuration shape, for the message
};

// The validated inputs of a call over B hand configurations, and its OpenMP loop.
struct HandBatch {
  const graspd::HandModel& h;
  int64_t B;
  const double* base;  // (B x 7)
  const double* q;     // (B x num_dofs), NULL for a hand without dofs
  const double* base_of(int64_t b) const { return base + 7 * b; }
  const double* q_of(int64_t b) const { return q ? q + int64_t(h.num_dofs()) * b : nullptr; }
  // fn(b, work) for every configuration, one HandWork per thread (see batch_work).
  template <typename Fn>
  void run(Fn fn) const;
};

// The one validator of batched hand calls: hand not NULL, B >= 0; when B > 0 also base (B x 7,
// finite, nonzero quaternions), q (B x num_dofs, finite) and every output (required ones not
// NULL, capacities large enough), in that order. Callers return early when B == 0.
HandBatch hand_batch(const graspd_hand* hand, int64_t B, const double* base, const double* q,
                     std::initializer_list<BatchOut> outputs = {});

template <typename Fn>
void HandBatch::run(Fn fn) const {
  const int nl = h.num_links();
  batch_work<graspd::HandWork>(B, [nl](graspd::HandWork& w) { w.resize(nl); }, fn);
}

}  // namespace graspd::capi
