#include "synth/synthesize.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include "common/error.hpp"
#include "common/parallel.hpp"
#include "common/rng.hpp"
#include "kinematics/fk.hpp"
#include "mesh/sample_surface.hpp"
#include "synth/hand_infer.hpp"

namespace graspd {
namespace {

// Rotation taking the orthonormal pair (a0, b0) to (a1, b1).
Mat3 frame_rotation(const Vec3& a0, const Vec3& b0, const Vec3& a1, const Vec3& b1) {
  Mat3 F0, F1;
  F0 << a0, b0, a0.cross(b0);
  F1 << a1, b1, a1.cross(b1);
  return F1 * F0.transpose();
}

// A point on the surface, uniform by area, and the outward normal there.
void sample_surface(const SdfGrid& g, const TriMesh& m, Rng& rng, Vec3& x, Vec3& n) {
  if (!m.faces.empty()) {
    // The area table is rebuilt per call: cheap next to an optimisation.
    const SurfaceSampler sampler = SurfaceSampler::of_mesh(m);
    if (sampler.empty()) fail(GRASPD_ERR_INVALID_MESH, "the object mesh has zero area");
    const SurfacePoint s = sampler.sample(rng.uniform(), rng);
    x = s.position;
    Vec3 gr;
    sdf_eval(g, x, gr, nullptr);
    n = gr.norm() > 1e-9 ? Vec3(gr.normalized()) : s.normal;
    return;
  }
  // No mesh (a file saved without one): random points in the mesh box projected onto phi = 0.
  for (int attempt = 0; attempt < 1000; ++attempt) {
    Vec3 p;
    for (int k = 0; k < 3; ++k) p[k] = g.bbox_min[k] + rng.uniform() * (g.bbox_max[k] - g.bbox_min[k]);
    Vec3 gr;
    for (int it = 0; it < 8; ++it) {
      const double phi = sdf_eval(g, p, gr, nullptr);
      if (!(gr.norm() > 1e-9)) break;
      p -= phi * gr.normalized();
    }
    const double phi = sdf_eval(g, p, gr, nullptr);
    if (std::abs(phi) < 0.25 * g.h && gr.norm() > 1e-9) {
      x = p;
      n = gr.normalized();
      return;
    }
  }
  fail(GRASPD_ERR_INVALID_MESH, "could not find the object's surface in its SDF grid");
}

}  // namespace

std::vector<Vec3> object_surface_points(const SdfGrid& g, const TriMesh& surface, int64_t n, uint64_t seed) {
  std::vector<Vec3> out;
  Rng rng(seed);
  if (!surface.faces.empty()) {
    const SurfaceSampler sampler = SurfaceSampler::of_mesh(surface);
    if (sampler.empty()) fail(GRASPD_ERR_INVALID_MESH, "the object mesh has zero area");
    for (int64_t i = 0; i < n; ++i) out.push_back(sampler.sample((double(i) + rng.uniform()) / double(n), rng).position);
    return out;
  }
  Vec3 x, nrm;
  for (int64_t i = 0; i < n; ++i) {
    sample_surface(g, surface, rng, x, nrm);
    out.push_back(x);
  }
  return out;
}

namespace {

struct Adamax {
  std::vector<double> m, u;
  int64_t t = 0;
  void init(size_t n) {
    m.assign(n, 0.0);
    u.assign(n, 0.0);
    t = 0;
  }
  // One step on x[b, e) with learning rate lr (t advanced by the caller once per step).
  void step(double* x, const double* g, size_t b, size_t e, double lr) {
    const double b1 = 0.9, b2 = 0.999, eps = 1e-12;
    const double a = lr / (1 - std::pow(b1, double(t)));
    double* __restrict M = m.data();
    double* __restrict U = u.data();
    for (size_t i = b; i < e; ++i) {
      M[i] = b1 * M[i] + (1 - b1) * g[i];
      U[i] = std::max(b2 * U[i], std::abs(g[i]));
      x[i] -= a * M[i] / (U[i] + eps);
    }
  }
};

struct Mdmm {
  int task_term = kTermTask;
  double c_task = 0, c_limit = 0, damping = 0;
  double mult_task = 0, mult_limit = 0;
  double w_phys = 0, w_range = 0, w_inter = 0;
  double g_task = 0, g_limit = 0;  // violations at this step
};

// Sets the weights of this step from the current values (MDMM: d/dx of
// f + lambda max(g, 0) + damping/2 max(g, 0)^2).
void mdmm_weigh(const double* terms, double* w, void* user) {
  Mdmm& s = *static_cast<Mdmm*>(user);
  s.g_task = terms[s.task_term] - s.c_task;
  s.g_limit = terms[kTermLimit] - s.c_limit;
  for (int k = 0; k < kNumTerms; ++k) w[k] = 0;
  w[kTermPhys] = s.w_phys;
  w[kTermRange] = s.w_range;
  w[kTermInter] = s.w_inter;
  w[s.task_term] = s.mult_task + s.damping * std::max(s.g_task, 0.0);
  w[kTermLimit] = s.mult_limit + s.damping * std::max(s.g_limit, 0.0);
}

// Smallest phi over the hand's contact points (hand_contact's per-point distances, r = 0).
double closest_distance(const HandModel& h, const SdfGrid& g, const double* base, const double* q) {
  std::vector<double> phi(size_t(h.num_points()));
  HandWork w;
  hand_contact(h, g, ContactParams{}, base, q, nullptr, nullptr, nullptr, phi.data(), w);
  return phi.empty() ? INFINITY : *std::min_element(phi.begin(), phi.end());
}

}  // namespace

void initial_hand_params(const HandModel& h, const SdfGrid& g, const TriMesh& surface, const HandFrame& f,
                         double approach_distance, uint64_t seed, double* params, int rolls) {
  Rng rng(seed);
  Vec3 a, n;
  sample_surface(g, surface, rng, a, n);
  // Palm frame relative to the base at the open pose.
  std::vector<Pose> poses(h.num_links());
  const double id[7] = {0, 0, 0, 0, 0, 0, 1};
  fk_link_poses(h, id, f.open_q.data(), poses.data());
  const Pose& Tp = poses[f.palm_link];
  const Vec3 nb = Tp.R * f.normal, fb = Tp.R * f.finger, cb = Tp.apply(f.center);
  // Target: palm normal against the surface normal, finger direction rolled about it; of
  // several rolls, the one across the object's shortest extent (the grasp axis of a gripper).
  const Vec3 t0 = n.unitOrthogonal();
  Mat3 R = Mat3::Identity();
  double best = INFINITY;
  for (int k = 0; k < std::max(rolls, 1); ++k) {
    const double roll = 2 * M_PI * rng.uniform();
    const Vec3 t = std::cos(roll) * t0 + std::sin(roll) * n.cross(t0);
    const Mat3 Rk = frame_rotation(nb, fb, -n, t);
    double width = 0;
    if (rolls > 1 && !surface.vertices.empty()) {
      const Vec3 axis = Rk * fb;
      double lo = INFINITY, hi = -INFINITY;
      for (const Vec3& v : surface.vertices) lo = std::min(lo, v.dot(axis)), hi = std::max(hi, v.dot(axis));
      width = hi - lo;
    }
    if (k == 0 || width < best) best = width, R = Rk;
  }
  const double d = approach_distance > 0 ? approach_distance : auto_approach_distance(h, f);
  const Vec3 p = a + d * n - R * cb;
  const Eigen::Quaterniond qr(R);
  params[0] = p.x();
  params[1] = p.y();
  params[2] = p.z();
  params[3] = qr.x();
  params[4] = qr.y();
  params[5] = qr.z();
  params[6] = qr.w();
  std::copy(f.open_q.begin(), f.open_q.end(), params + 7);
}

int initial_rolls(const HandModel& h) { return infer_hand(h).gripper ? kGripperRolls : 1; }

namespace {

// One optimisation run (a candidate): its parameters, optimiser and MDMM state, and scratch.
struct Run {
  std::vector<double> x, grad, history;
  double terms[kNumTerms] = {};
  double r0 = 0, base_r = 0;  // coarse-to-fine start offset; the setup's contact.r [m]
  EnergySetup s;
  EnergyWork w;
  Mdmm md;
  Adamax opt;
};

void run_init(Run& run, const HandModel& h, const SdfGrid& g, const TriMesh& surface, const HandFrame& f,
              const EnergySetup& setup, const SynthOptions& o, uint64_t seed, int64_t hist_n, int rolls) {
  const int n = energy_num_params(h, setup);
  run.x.assign(size_t(n), 0.0);
  run.grad.assign(size_t(n), 0.0);
  initial_hand_params(h, g, surface, f, o.approach_distance, seed, run.x.data(), rolls);
  run.r0 = o.coarse_to_fine ? std::max(closest_distance(h, g, run.x.data(), run.x.data() + 7) - o.c2f_margin, 0.0) : 0.0;
  run.s = setup;
  run.base_r = setup.contact.r;
  run.md.task_term = setup.relaxed ? kTermTask : kTermGrasp;
  run.md.c_task = o.c_task / setup.v_ref;
  run.md.c_limit = o.c_limit;
  run.md.damping = o.damping;
  run.md.w_phys = setup.relaxed ? 1.0 : 0.0;
  run.md.w_range = o.w_range;
  run.md.w_inter = o.w_inter;
  run.opt.init(size_t(n));
  run.history.assign(size_t(hist_n) * size_t(synth_history_row(h)), 0.0);
}

// Steps [from, to) of one run (c2f_steps: the coarse-to-fine schedule's length).
void run_steps(Run& run, const HandModel& h, const SdfGrid& g, const SynthOptions& o, const std::vector<double>& lr_dof,
               int64_t from, int64_t to, int64_t c2f_steps, int64_t hist_n, const std::function<bool()>& tick) {
  const int nd = h.num_dofs(), n = int(run.x.size());
  bool need[kNumTerms] = {true, true, true, true, true, false};
  need[kTermGrasp] = !run.s.relaxed;
  const size_t row = size_t(synth_history_row(h));
  double* x = run.x.data();
  for (int64_t step = from; step < to; ++step) {
    const double frac = c2f_steps > 0 ? std::max(0.0, 1.0 - double(step) / double(c2f_steps)) : 0.0;
    run.s.contact.r = run.base_r + run.r0 * frac;  // the setup's r: a standing offset under the schedule
    grasp_energy(h, g, run.s, x, nullptr, need, run.terms, run.grad.data(), run.w, mdmm_weigh, &run.md);
    if (!all_finite(run.grad.data(), n)) fail(GRASPD_ERR_NON_FINITE, "synthesis produced a non-finite gradient at step ", step);
    ++run.opt.t;
    run.opt.step(x, run.grad.data(), 0, 7, o.lr_pose);
    for (int j = 0; j < nd; ++j) run.opt.step(x, run.grad.data(), size_t(7 + j), size_t(8 + j), lr_dof[size_t(j)]);
    if (run.s.relaxed) {
      run.opt.step(x, run.grad.data(), size_t(7 + nd), size_t(n), o.lr_force);
      for (int i = 7 + nd; i < n; ++i) x[i] = std::max(x[i], 0.0);
    }
    if (o.project_limits)
      for (int j = 0; j < nd; ++j) x[7 + j] = std::clamp(x[7 + j], h.dof_lower[size_t(j)], h.dof_upper[size_t(j)]);
    const double qn = std::sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6]);
    for (int c = 3; c < 7; ++c) x[c] /= qn;
    run.md.mult_task = std::max(0.0, run.md.mult_task + o.lr_multiplier * run.md.g_task);
    run.md.mult_limit = std::max(0.0, run.md.mult_limit + o.lr_multiplier * run.md.g_limit);
    if (hist_n && (step + 1) % o.history_every == 0 && (step + 1) / o.history_every <= hist_n) {
      double* hrow = run.history.data() + size_t((step + 1) / o.history_every - 1) * row;
      hrow[0] = double(step + 1);
      std::copy(run.terms, run.terms + kNumTerms, hrow + 1);
      std::copy(x, x + 7 + nd, hrow + 1 + kNumTerms);  // the hand after this step
    }
    if (!tick()) return;
  }
}

}  // namespace

uint64_t candidate_seed(uint64_t seed, int64_t c) {
  if (c == 0) return seed;
  Rng rng(seed ^ (0x9E3779B97F4A7C15ull * uint64_t(c)));
  return rng.next();
}

double candidate_score(const double* terms, bool relaxed) {
  return relaxed ? terms[kTermTask] : terms[kTermGrasp];
}

void synthesize(const HandModel& h, const SdfGrid& g, const TriMesh& surface, const HandFrame& f,
                const EnergySetup& setup, const SynthOptions& o, int64_t N, const uint64_t* seeds,
                std::vector<SynthResult>& out, const SynthProgress& progress) {
  if (o.steps < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "steps must be >= 0");
  if (o.candidates < 1) fail(GRASPD_ERR_INVALID_ARGUMENT, "candidates must be >= 1");
  if (o.finalists < 1) fail(GRASPD_ERR_INVALID_ARGUMENT, "finalists must be >= 1");
  if (o.object_points < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "object_points must be >= 0");
  if (!(o.object_margin >= 0 && std::isfinite(o.object_margin)))
    fail(GRASPD_ERR_INVALID_ARGUMENT, "object_margin must be a finite number >= 0 [m]");
  if (!(o.candidate_fraction >= 0 && o.candidate_fraction <= 1))
    fail(GRASPD_ERR_INVALID_ARGUMENT, "candidate_fraction must be in [0, 1]");
  if (int(f.open_q.size()) != h.num_dofs()) fail(GRASPD_ERR_INVALID_ARGUMENT, "open pose has the wrong size");
  const int rolls = initial_rolls(h);  // docs/method.md#initialisation
  const int64_t P = o.candidates, F = std::min(o.finalists, o.candidates);
  const int64_t screen = P > 1 ? int64_t(std::llround(o.candidate_fraction * double(o.steps))) : 0;
  const int64_t total = N * (P * screen + F * (o.steps - screen));
  out.assign(size_t(N), SynthResult());
  const int64_t c2f_steps = int64_t(std::llround(o.c2f_fraction * double(o.steps)));
  const int64_t report_every = std::max<int64_t>(1, total / 100);
  std::atomic<int64_t> done{0};
  std::atomic<bool> cancelled{false};
  RegionErrors errors;
  const int64_t hist_n = o.history_every > 0 ? o.steps / o.history_every : 0;

  // Grasps are independent: each runs its candidates and all its steps on one thread, so it
  // depends on its seed alone. Whichever thread passes the next 1% mark reports, one at a
  // time (the mutex; a thread that finds it held skips the report); next_report is read by
  // every thread, so it is atomic.
  std::mutex report_mutex;
  std::atomic<int64_t> next_report{0};
  const std::function<bool()> tick = [&] {
    if (cancelled.load(std::memory_order_relaxed)) return false;
    const int64_t d = done.fetch_add(1, std::memory_order_relaxed) + 1;
    if (progress && d >= next_report.load(std::memory_order_relaxed) && report_mutex.try_lock()) {
      if (d >= next_report.load(std::memory_order_relaxed)) {
        next_report.store(d + report_every, std::memory_order_relaxed);
        if (!progress(d, total)) cancelled = true;
      }
      report_mutex.unlock();
    }
    return !cancelled.load(std::memory_order_relaxed);
  };
  // Learning rate of each joint: lr_pose [rad] for a revolute one; a prismatic one moves a
  // jaw as far per step as a revolute joint moves a finger of half the hand's size.
  std::vector<double> lr_dof(static_cast<size_t>(h.num_dofs()), o.lr_pose);
  const double lever = 0.5 * hand_size(h, f.palm_link, f.center, f.open_q);
  for (const HandJoint& jt : h.joints)
    if (jt.dof >= 0 && !jt.is_mimic && jt.type == UrdfJoint::Prismatic) lr_dof[size_t(jt.dof)] = o.lr_pose * lever;
  // The object's surface points for L_inter, the same for every grasp (a fixed seed).
  EnergySetup base = setup;
  if (o.object_points > 0)
    base.object = make_object_points(object_surface_points(g, surface, o.object_points, 0x0b7ec7u), o.object_margin);
  const int nt = num_threads(o.threads);
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt) if (N > 1)
  for (int64_t k = 0; k < N; ++k) {
    errors.run([&] {
      // Screening: every candidate runs the first `screen` steps; the F with the lowest
      // scores (candidate_score; ties: the lower index) run to the end, and the finalist with
      // the lowest score at its final parameters is the grasp.
      std::vector<Run> runs(static_cast<size_t>(P));
      std::vector<std::pair<double, int64_t>> ranked;
      for (int64_t c = 0; c < P; ++c) {
        run_init(runs[size_t(c)], h, g, surface, f, base, o, candidate_seed(seeds[k], c), hist_n, rolls);
        run_steps(runs[size_t(c)], h, g, o, lr_dof, 0, screen, c2f_steps, hist_n, tick);
        if (cancelled) return;
        const double sc = P > 1 ? candidate_score(runs[size_t(c)].terms, setup.relaxed) : 0.0;
        ranked.emplace_back(std::isnan(sc) ? INFINITY : sc, c);
      }
      std::stable_sort(ranked.begin(), ranked.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      bool all[kNumTerms] = {true, true, true, true, true, true};
      all[kTermTask] = all[kTermPhys] = setup.relaxed;
      int64_t best = ranked[0].second;
      double best_score = INFINITY;
      std::vector<double> final_terms(kNumTerms);
      SynthResult& res = out[size_t(k)];
      for (int64_t j = 0; j < F; ++j) {
        Run& run = runs[size_t(ranked[size_t(j)].second)];
        run_steps(run, h, g, o, lr_dof, screen, o.steps, c2f_steps, hist_n, tick);
        if (cancelled) return;
        run.s.contact.r = run.base_r;
        grasp_energy(h, g, run.s, run.x.data(), nullptr, all, final_terms.data(), nullptr, run.w);
        const double sc = candidate_score(final_terms.data(), setup.relaxed);
        if (j == 0 || sc < best_score) {
          best_score = sc, best = ranked[size_t(j)].second;
          std::copy(final_terms.begin(), final_terms.end(), res.terms);
        }
      }
      Run& run = runs[size_t(best)];
      res.params = run.x;
      res.r0 = run.r0;
      res.history = std::move(run.history);
      res.candidate = best;
    });
  }
  errors.rethrow();
  if (cancelled) fail(GRASPD_ERR_CANCELLED, "synthesis cancelled");
  if (progress) progress(total, total);
}

}  // namespace graspd
