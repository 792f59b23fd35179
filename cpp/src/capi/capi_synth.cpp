// C ABI of grasp synthesis: hand frames, the objective and the optimiser.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include "capi/capi_internal.hpp"
#include "common/parallel.hpp"
#include "synth/approach.hpp"
#include "synth/disturbances.hpp"
#include "synth/hand_infer.hpp"
#include "synth/relaxed_kernel.hpp"
#include "synth/synthesize.hpp"
#include "synth/terms.hpp"

using namespace graspd::capi;
using graspd::fail;

namespace {

void frame_out(const graspd::HandModel& h, const graspd::HandFrame& f, graspd_hand_frame* out, double* open_q,
               int64_t open_q_capacity) {
  need(out, "out");
  if (h.num_dofs() > 0) need(open_q, "open_q");
  if (open_q_capacity < h.num_dofs())
    fail(GRASPD_ERR_INVALID_ARGUMENT, "open_q holds ", open_q_capacity, " values; the hand has ", h.num_dofs(),
         " degrees of freedom");
  out->palm_link = f.palm_link;
  for (int k = 0; k < 3; ++k) {
    out->center[k] = f.center[k];
    out->normal[k] = f.normal[k];
    out->finger[k] = f.finger[k];
  }
  std::copy(f.open_q.begin(), f.open_q.end(), open_q);
}

graspd::HandFrame frame_in(const graspd::HandModel& h, const graspd_hand_frame* fr, const double* open_q) {
  need(fr, "frame");
  if (fr->palm_link < 0 || fr->palm_link >= h.num_links())
    fail(GRASPD_ERR_INVALID_ARGUMENT, "frame.palm_link ", fr->palm_link, " is not a link index");
  need_finite(fr->center, 3, "frame.center");
  need_finite(fr->normal, 3, "frame.normal");
  need_finite(fr->finger, 3, "frame.finger");
  graspd::HandFrame f;
  f.palm_link = int(fr->palm_link);
  f.center = graspd::load3(fr->center);
  f.normal = graspd::load3(fr->normal);
  f.finger = graspd::load3(fr->finger);
  if (!(f.normal.norm() > 1e-9)) fail(GRASPD_ERR_INVALID_ARGUMENT, "frame.normal is zero");
  f.normal.normalize();
  f.finger -= f.finger.dot(f.normal) * f.normal;
  if (!(f.finger.norm() > 1e-9)) fail(GRASPD_ERR_INVALID_ARGUMENT, "frame.finger is zero or parallel to normal");
  f.finger.normalize();
  const int nd = h.num_dofs();
  if (nd > 0) {
    need(open_q, "open_q");
    need_finite(open_q, nd, "open_q");
  }
  f.open_q.assign(open_q, open_q + nd);
  return f;
}

graspd::EnergySetup setup_in(const graspd_energy_setup* s) {
  need(s, "setup");
  graspd::EnergySetup e;
  e.contact = graspd::to_params(&s->contact);
  e.sim = to_sim(&s->sim, s->num_sims, s->initial);
  if (s->relaxed != 0 && s->relaxed != 1) fail(GRASPD_ERR_INVALID_ARGUMENT, "setup.relaxed must be 0 or 1");
  e.relaxed = s->relaxed == 1;
  if (e.relaxed && e.sim.num_sims() == 0)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "setup: the relaxed objective needs at least one simulation");
  const int groups = e.relaxed ? graspd::energy_num_sim_groups(e.sim) : 0;
  if (groups > graspd::kMaxSimGroups)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "setup: at most ", graspd::kMaxSimGroups,
         " initial object velocities apart from rest (a velocity and its opposite count once), got ", groups);
  e.finish();
  return e;
}

void check_params(const graspd::HandModel& h, const graspd::EnergySetup& s, int64_t B, const double* params) {
  need(params, "params");
  const int n = graspd::energy_num_params(h, s);
  need_finite(params, B * n, "params");
  for (int64_t b = 0; b < B; ++b) {
    const double* x = params + n * b;
    if (!(x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6] > 1e-24))
      fail(GRASPD_ERR_INVALID_ARGUMENT, "base quaternion of parameter vector ", b, " is zero");
    if (s.relaxed)
      for (int i = 7 + h.num_dofs(); i < n; ++i)
        if (x[i] < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "lambda must be >= 0 (params[", b, "][", i, "] = ", x[i], ")");
  }
}

graspd::SynthOptions options_in(const graspd_synth_options* o) {
  graspd::SynthOptions r;
  if (!o) return r;
  const std::pair<const char*, double> vals[] = {
      {"c2f_fraction", o->c2f_fraction}, {"c2f_margin", o->c2f_margin},       {"lr_pose", o->lr_pose},
      {"lr_force", o->lr_force},         {"lr_multiplier", o->lr_multiplier}, {"c_task", o->c_task},
      {"c_limit", o->c_limit},           {"damping", o->damping},             {"w_range", o->w_range},
      {"w_inter", o->w_inter},           {"approach_distance", o->approach_distance},
      {"candidate_fraction", o->candidate_fraction}, {"object_margin", o->object_margin}};
  for (const auto& v : vals)
    if (!std::isfinite(v.second)) fail(GRASPD_ERR_NON_FINITE, "options.", v.first, " is not finite (", v.second, ")");
  if (o->steps < 0 || o->steps > 100000000) fail(GRASPD_ERR_INVALID_ARGUMENT, "options.steps must be in [0, 1e8]");
  if (o->c2f_fraction < 0 || o->c2f_fraction > 1) fail(GRASPD_ERR_INVALID_ARGUMENT, "options.c2f_fraction must be in [0, 1]");
  for (double v : {o->lr_pose, o->lr_force, o->lr_multiplier, o->damping, o->w_range, o->w_inter, o->c2f_margin})
    if (v < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "synth options: rates, weights, damping and margin must be >= 0");
  if (o->approach_distance < 0)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "options.approach_distance must be >= 0 (0: from the hand's size)");
  if (o->candidates < 1 || o->candidates > 1000)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "options.candidates must be in [1, 1000]");
  if (o->candidate_fraction < 0 || o->candidate_fraction > 1)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "options.candidate_fraction must be in [0, 1]");
  if (o->finalists < 1 || o->finalists > 1000)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "options.finalists must be in [1, 1000]");
  if (o->history_every < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "options.history_every must be >= 0");
  if (o->object_points < 0 || o->object_points > 1000000)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "options.object_points must be in [0, 1e6]");
  if (o->object_margin < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "options.object_margin must be >= 0 [m]");
  if (o->threads < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "options.threads must be >= 0 (0: the default)");
  r.steps = o->steps;
  r.c2f_fraction = o->c2f_fraction;
  r.c2f_margin = o->c2f_margin;
  r.coarse_to_fine = o->coarse_to_fine != 0;
  r.lr_pose = o->lr_pose;
  r.lr_force = o->lr_force;
  r.lr_multiplier = o->lr_multiplier;
  r.c_task = o->c_task;
  r.c_limit = o->c_limit;
  r.damping = o->damping;
  r.w_range = o->w_range;
  r.w_inter = o->w_inter;
  r.approach_distance = o->approach_distance;
  r.history_every = o->history_every;
  r.project_limits = o->project_limits != 0;
  r.threads = o->threads;
  r.candidates = o->candidates;
  r.candidate_fraction = o->candidate_fraction;
  r.finalists = o->finalists;
  r.object_points = o->object_points;
  r.object_margin = o->object_margin;
  return r;
}

}  // namespace

extern "C" {

graspd_status graspd_hand_frame_default(const graspd_hand* hand, graspd_hand_frame* out, double* open_q,
                                        int64_t open_q_capacity) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    frame_out(h, graspd::default_hand_frame(h), out, open_q, open_q_capacity);
  });
}

graspd_status graspd_hand_frame_from_spec(const graspd_hand* hand, const char* spec_path, graspd_hand_frame* out,
                                          double* open_q, int64_t open_q_capacity) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(spec_path, "spec_path");
    if (open_q_capacity < h.num_dofs())  // before reading the file
      fail(GRASPD_ERR_INVALID_ARGUMENT, "open_q holds ", open_q_capacity, " values; the hand has ", h.num_dofs(),
           " degrees of freedom");
    std::ifstream in(spec_path, std::ios::binary);
    if (!in) fail(GRASPD_ERR_IO, "cannot open hand-spec file '", spec_path, "'");
    std::ostringstream ss;
    ss << in.rdbuf();
    graspd::HandFrame f = graspd::default_hand_frame(h);
    graspd::apply_hand_spec(h, ss.str(), spec_path, f);
    frame_out(h, f, out, open_q, open_q_capacity);
  });
}

graspd_status graspd_hand_inferred(const graspd_hand* hand, int32_t* close_sign, int64_t close_sign_capacity,
                                   int32_t* role, int64_t role_capacity, double* closed_q, int64_t closed_q_capacity,
                                   double* size, int32_t* gripper) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const int64_t nd = h.num_dofs();
    auto room = [&](const void* p, int64_t cap, const char* name) {
      if (p && cap < nd)
        fail(GRASPD_ERR_INVALID_ARGUMENT, name, " holds ", cap, " values; the hand has ", nd, " degrees of freedom");
    };
    room(close_sign, close_sign_capacity, "close_sign");
    room(role, role_capacity, "role");
    room(closed_q, closed_q_capacity, "closed_q");
    const graspd::HandInference m = graspd::infer_hand(h);
    for (int64_t j = 0; j < nd; ++j) {
      if (close_sign) close_sign[j] = m.close_sign[size_t(j)];
      if (role) role[j] = int32_t(m.role[size_t(j)]);
      if (closed_q) closed_q[j] = m.closed_q[size_t(j)];
    }
    if (size) *size = m.size;
    if (gripper) *gripper = m.gripper ? 1 : 0;
  });
}

void graspd_approach_options_default(graspd_approach_options* o) {
  if (!o) return;
  const graspd::ApproachOptions d;
  o->open_min = d.open_min;
  o->open_step = d.open_step;
  o->clearance = d.clearance;
  o->squeeze = d.squeeze;
  o->squeeze_travel = d.squeeze_travel;
}

graspd_status graspd_grasp_approach(const graspd_hand* hand, const graspd_sdf* sdf,
                                    const graspd_approach_options* options, int64_t B, const double* base,
                                    const double* q, double* pregrasp, int64_t pregrasp_capacity, double* squeeze,
                                    int64_t squeeze_capacity, double* open_fraction, double* depth) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const graspd::SdfGrid& g = grid_of(sdf);
    need_count(B, "B");
    const int64_t nd = h.num_dofs();
    graspd::ApproachOptions o;
    if (options) {
      o = graspd::ApproachOptions{options->open_min, options->open_step, options->clearance, options->squeeze,
                                  options->squeeze_travel};
      need_finite(&o.open_min, 1, "options.open_min");
      need_finite(&o.open_step, 1, "options.open_step");
      need_finite(&o.clearance, 1, "options.clearance");
      need_finite(&o.squeeze, 1, "options.squeeze");
      need_finite(&o.squeeze_travel, 1, "options.squeeze_travel");
      if (!(o.open_min >= 0 && o.open_min <= 1))
        fail(GRASPD_ERR_INVALID_ARGUMENT, "options.open_min ", o.open_min, " is not in [0, 1]");
      if (!(o.open_step > 0)) fail(GRASPD_ERR_INVALID_ARGUMENT, "options.open_step ", o.open_step, " is not > 0");
      if (!(o.squeeze >= 0)) fail(GRASPD_ERR_INVALID_ARGUMENT, "options.squeeze ", o.squeeze, " is negative");
      if (!(o.squeeze_travel >= 0))
        fail(GRASPD_ERR_INVALID_ARGUMENT, "options.squeeze_travel ", o.squeeze_travel, " is negative");
    }
    if (B == 0) return;
    check_base(base, B);
    check_q(h, q, B);
    if (nd > 0) {
      need(pregrasp, "pregrasp");
      need(squeeze, "squeeze");
    }
    need_capacity(pregrasp, pregrasp_capacity, B * nd, "pregrasp", "B x num_dofs");
    need_capacity(squeeze, squeeze_capacity, B * nd, "squeeze", "B x num_dofs");
    const graspd::HandInference m = graspd::infer_hand(h);
    struct NoWork {};
    batch_work<NoWork>(B, [](NoWork&) {}, [&](int64_t b, NoWork&) {
      const graspd::Approach a = graspd::grasp_approach(h, g, m.close_sign, base + 7 * b, q + nd * b, o);
      std::copy(a.pregrasp.begin(), a.pregrasp.end(), pregrasp + nd * b);
      std::copy(a.squeeze.begin(), a.squeeze.end(), squeeze + nd * b);
      if (open_fraction) open_fraction[b] = a.open_fraction;
      if (depth) {
        depth[2 * b] = a.depth_pregrasp;
        depth[2 * b + 1] = a.depth_grasp;
      }
    });
  });
}

uint64_t graspd_synth_candidate_seed(uint64_t seed, int64_t c) { return graspd::candidate_seed(seed, c < 0 ? 0 : c); }

const char* graspd_term_name(int k) { return graspd::term_name(k); }

const char* graspd_disturbance_name(int64_t i) {
  const auto& names = graspd::disturbance_names();
  return i >= 0 && i < int64_t(names.size()) ? names[size_t(i)].c_str() : nullptr;
}

graspd_status graspd_disturbances(const char* name, double length, double* out, int64_t* n) {
  return guard([&] {
    need(name, "name");
    need(n, "n");
    const std::vector<double> v = graspd::disturbances(name, length);
    const int64_t rows = int64_t(v.size() / 6), capacity = *n;
    *n = rows;
    if (!out) return;
    if (capacity < rows)
      fail(GRASPD_ERR_INVALID_ARGUMENT, "disturbances '", name, "' have ", rows, " rows, out holds ", capacity);
    std::copy(v.begin(), v.end(), out);
  });
}

graspd_status graspd_energy_num_params(const graspd_hand* hand, const graspd_energy_setup* setup, int64_t* out) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(setup, "setup");
    need(out, "out");
    graspd::EnergySetup s;
    s.relaxed = setup->relaxed != 0;
    *out = graspd::energy_num_params(h, s);
  });
}

graspd_status graspd_energy_scales(const graspd_energy_setup* setup, double* v_ref, double* F_ref) {
  return guard([&] {
    const graspd::EnergySetup s = setup_in(setup);
    if (v_ref) *v_ref = s.v_ref;
    if (F_ref) *F_ref = s.F_ref;
  });
}

graspd_status graspd_energy(const graspd_hand* hand, const graspd_sdf* sdf, const graspd_energy_setup* setup,
                            int64_t B, const double* params, const double* weights, int with_grasp, double* terms,
                            double* grad) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const graspd::SdfGrid& g = grid_of(sdf);
    const graspd::EnergySetup s = setup_in(setup);
    need_count(B, "B");
    if (B == 0) return;
    check_params(h, s, B, params);
    need(terms, "terms");
    double w[graspd::kNumTerms] = {};
    if (weights) {
      need_finite(weights, graspd::kNumTerms, "weights");
      std::copy(weights, weights + graspd::kNumTerms, w);
    } else if (grad) {
      fail(GRASPD_ERR_INVALID_ARGUMENT, "weights must not be NULL when grad is asked for");
    }
    bool needed[graspd::kNumTerms] = {true, true, true, true, true, with_grasp != 0 || w[graspd::kTermGrasp] != 0};
    const int n = graspd::energy_num_params(h, s);
    batch_work<graspd::EnergyWork>(B, [](graspd::EnergyWork&) {}, [&](int64_t b, graspd::EnergyWork& work) {
      graspd::grasp_energy(h, g, s, params + n * b, w, needed, terms + graspd::kNumTerms * b,
                           grad ? grad + n * b : nullptr, work);
    });
  });
}

void graspd_synth_options_default(graspd_synth_options* o) {
  if (!o) return;
  const graspd::SynthOptions d;
  o->steps = d.steps;
  o->c2f_fraction = d.c2f_fraction;
  o->c2f_margin = d.c2f_margin;
  o->coarse_to_fine = d.coarse_to_fine ? 1 : 0;
  o->lr_pose = d.lr_pose;
  o->lr_force = d.lr_force;
  o->lr_multiplier = d.lr_multiplier;
  o->c_task = d.c_task;
  o->c_limit = d.c_limit;
  o->damping = d.damping;
  o->w_range = d.w_range;
  o->w_inter = d.w_inter;
  o->approach_distance = d.approach_distance;
  o->candidates = d.candidates;
  o->candidate_fraction = d.candidate_fraction;
  o->finalists = d.finalists;
  o->object_points = d.object_points;
  o->object_margin = d.object_margin;
  o->history_every = d.history_every;
  o->project_limits = d.project_limits ? 1 : 0;
  o->threads = d.threads;
}

graspd_status graspd_synth_initial(const graspd_hand* hand, const graspd_sdf* sdf, const graspd_hand_frame* frame,
                                   const double* open_q, double approach_distance, int64_t N, const uint64_t* seeds,
                                   double* out, int64_t out_capacity) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(sdf, "sdf");
    const graspd::HandFrame f = frame_in(h, frame, open_q);
    if (!(approach_distance >= 0) || !std::isfinite(approach_distance))
      fail(GRASPD_ERR_INVALID_ARGUMENT, "approach_distance must be a number >= 0 (0: from the hand's size)");
    need_count(N, "N");
    if (N == 0) return;
    need(seeds, "seeds");
    need(out, "out");
    const int n = 7 + h.num_dofs();
    const std::string shape = "N = " + std::to_string(N) + " x (7 + num_dofs)";
    need_capacity(out, out_capacity, N * n, "out", shape.c_str());
    const int rolls = graspd::initial_rolls(h);  // as graspd_synthesize
    for (int64_t k = 0; k < N; ++k)
      graspd::initial_hand_params(h, sdf->grid, sdf->mesh, f, approach_distance, seeds[k], out + n * k, rolls);
  });
}

graspd_status graspd_synthesize(const graspd_hand* hand, const graspd_sdf* sdf, const graspd_hand_frame* frame,
                                const double* open_q, const graspd_energy_setup* setup,
                                const graspd_synth_options* options, int64_t N, const uint64_t* seeds, double* params,
                                int64_t params_capacity, double* terms, double* r0, double* history,
                                int64_t history_capacity, graspd_progress_fn progress, void* user) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(sdf, "sdf");
    const graspd::HandFrame f = frame_in(h, frame, open_q);
    const graspd::EnergySetup s = setup_in(setup);
    const graspd::SynthOptions o = options_in(options);
    need_count(N, "N");
    if (N == 0) return;
    need(seeds, "seeds");
    need(params, "params");
    need(terms, "terms");
    const int n = graspd::energy_num_params(h, s);
    const std::string per_grasp = "N = " + std::to_string(N) + " x " + std::to_string(n) + " parameters";
    need_capacity(params, params_capacity, N * n, "params", per_grasp.c_str());
    const int64_t H = o.history_every > 0 ? o.steps / o.history_every : 0, row = graspd::synth_history_row(h);
    const std::string per_row = "N = " + std::to_string(N) + " x H = " + std::to_string(H) + " x (14 + num_dofs)";
    need_capacity(history, history_capacity, N * H * row, "history", per_row.c_str());
    std::vector<graspd::SynthResult> res;
    graspd::SynthProgress cb;
    if (progress) cb = [&](int64_t d, int64_t t) { return progress(d, t, user) == 0; };
    graspd::synthesize(h, sdf->grid, sdf->mesh, f, s, o, N, seeds, res, cb);
    for (int64_t k = 0; k < N; ++k) {
      std::copy(res[k].params.begin(), res[k].params.end(), params + n * k);
      std::copy(res[k].terms, res[k].terms + graspd::kNumTerms, terms + graspd::kNumTerms * k);
      if (r0) r0[k] = res[k].r0;
      if (history) std::copy(res[k].history.begin(), res[k].history.end(), history + res[k].history.size() * k);
    }
  });
}

}  // extern "C"
