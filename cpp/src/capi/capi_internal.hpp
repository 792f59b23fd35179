// Shared by the C ABI translation units: the opaque handle types and the argument
// checks. Nothing here is exported (cmake/graspd.map keeps only graspd_*).
#pragma once
#include <memory>
#include <string>

#include "common/error.hpp"
#include "common/parallel.hpp"
#include "contact/grasp_metric.hpp"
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

}  // namespace graspd::capi
