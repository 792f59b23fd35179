// graspd_cli synth: load the hand and the object, synthesise, copy the results out.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <unistd.h>

#include "cli_common.hpp"
#include "synth.hpp"

namespace graspd_cli {

namespace {
struct Progress {
  bool on;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
};

// Called from one thread at a time (graspd_synthesize's contract).
int progress_cb(int64_t done, int64_t total, void* user) {
  Progress& p = *static_cast<Progress*>(user);
  if (!p.on) return 0;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - p.t0).count();
  const double eta = done ? el * double(total - done) / double(done) : 0.0;
  std::fprintf(stderr, "\rsynthesising: %5.1f%%  %6.1f s elapsed, ~%5.1f s left ", 100.0 * double(done) / double(total),
               el, eta);
  if (done >= total) std::fputc('\n', stderr);
  std::fflush(stderr);
  return 0;
}
}  // namespace

// An object more than 10 times the hand's size across, or less than 0.02 times: a warning that
// its mesh is likely in other units (graspd.synth.scale_mismatch, the same rule and words).
static void warn_scale(const graspd_hand* hand, const graspd_sdf* sdf) {
  double hand_size = 0;
  graspd_sdf_info info;
  if (graspd_hand_inferred(hand, nullptr, 0, nullptr, 0, nullptr, 0, &hand_size, nullptr) != GRASPD_OK ||
      graspd_sdf_get_info(sdf, &info) != GRASPD_OK)
    return;
  double size = 0;
  for (int k = 0; k < 3; ++k) size = std::max(size, info.bbox_max[k] - info.bbox_min[k]);
  if (!(hand_size > 0 && size > 0)) return;
  const double ratio = size / hand_size;
  if (ratio >= 0.02 && ratio <= 10.0) return;
  std::fprintf(stderr,
               "graspd_cli synth: warning: the object is %.3g m across and the hand %.3g m (%.3g times its size): is "
               "the mesh in other units than metres (millimetres, centimetres)? Give the scale that makes it metres "
               "(--scale, Object.from_mesh(scale=)); graspd never rescales an object by itself\n",
               size, hand_size, ratio);
}

int run_synthesis(const SynthArgs& a, SynthRun* run) {
  graspd_hand_options ho;
  graspd_hand_options_default(&ho);
  ho.base_link = a.base_link.empty() ? nullptr : a.base_link.c_str();
  ho.package_dirs = a.package_dirs.empty() ? nullptr : a.package_dirs.c_str();
  ho.n_points = a.points;
  ho.extra_collision_pairs = a.extra_collision_pairs.empty() ? nullptr : a.extra_collision_pairs.c_str();
  ho.remove_collision_pairs = a.remove_collision_pairs.empty() ? nullptr : a.remove_collision_pairs.c_str();
  ho.self_collision_margin = a.self_collision_margin;
  graspd_hand* hand_raw = nullptr;
  if (graspd_hand_create_from_urdf(a.urdf.c_str(), &ho, &hand_raw) != GRASPD_OK)
    return fail("synth", "cannot load the hand");
  const HandPtr hand(hand_raw);
  int64_t nl, nd, nj, np;
  graspd_hand_get_sizes(hand.get(), &nl, &nd, &nj, &np);
  graspd_hand_frame frame;
  std::vector<double> open_q(nd);
  const graspd_status fs = a.hand_spec.empty()
                               ? graspd_hand_frame_default(hand.get(), &frame, open_q.data(), nd)
                               : graspd_hand_frame_from_spec(hand.get(), a.hand_spec.c_str(), &frame, open_q.data(), nd);
  if (fs != GRASPD_OK) return fail("synth", "cannot read the hand-spec");
  graspd_sdf* sdf_raw = nullptr;
  if (graspd_sdf_create_from_file(a.mesh.c_str(), a.scale, a.resolution, 0.01, &sdf_raw) != GRASPD_OK)
    return fail("synth", "cannot build the object");
  const SdfPtr sdf(sdf_raw);
  warn_scale(hand.get(), sdf.get());
  warn_cannot_close("synth", hand.get(), nd);
  // Object dynamics: mass properties of a closed mesh, else a solid box of its bounds.
  graspd_energy_setup setup{};
  graspd_contact_params_default(&setup.contact);
  setup.contact.alpha = a.alpha;
  graspd_sim_params_default(&setup.sim);
  if (graspd_sim_params_of_object(sdf.get(), a.mass, &setup.sim, nullptr) != GRASPD_OK)
    return fail("synth", "object dynamics");
  // The disturbance set, from the library's table ("axes+spin" reads the radius of gyration).
  int64_t rows = 0;
  if (graspd_disturbances(a.disturbances.c_str(), setup.sim.length, nullptr, &rows) != GRASPD_OK)
    return fail("synth", "disturbances");
  std::vector<double> initial(size_t(rows) * 6);
  if (graspd_disturbances(a.disturbances.c_str(), setup.sim.length, initial.data(), &rows) != GRASPD_OK)
    return fail("synth", "disturbances");
  setup.num_sims = rows;
  setup.initial = initial.data();
  setup.relaxed = a.relaxed ? 1 : 0;
  graspd_synth_options so;
  graspd_synth_options_default(&so);
  so.lr_pose = a.lr_pose;
  so.lr_force = a.lr_force;
  so.steps = a.steps;
  so.coarse_to_fine = a.coarse_to_fine ? 1 : 0;
  so.history_every = a.history_every;
  so.threads = int(a.threads);  // 0: the library default (all cores)
  so.c_task = a.c_task;
  so.candidates = a.candidates;
  so.candidate_fraction = a.candidate_fraction;
  so.finalists = a.finalists;
  so.object_points = a.object_points;
  so.object_margin = a.object_margin;
  so.approach_distance = a.approach_distance;
  so.c_limit = a.c_limit;

  SynthRun& r = *run;
  for (int64_t j = 0; j < nd; ++j) r.dof_names.push_back(graspd_hand_dof_name(hand.get(), j));
  r.num_contact_points = np;
  r.relaxed = a.relaxed;
  r.c_task = so.c_task;
  r.c_limit = so.c_limit;
  r.c2f_fraction = so.c2f_fraction;
  if (graspd_energy_scales(&setup, &r.v_ref, nullptr) != GRASPD_OK) return fail("synth", "synthesis setup");
  if (graspd_energy_num_params(hand.get(), &setup, &r.n) != GRASPD_OK) return fail("synth", "synthesis setup");
  const long long num = a.num;
  r.seeds.resize(num);
  for (long long k = 0; k < num; ++k) r.seeds[k] = uint64_t(a.seed + k);
  r.params.resize(size_t(num * r.n));
  r.terms.resize(size_t(num * GRASPD_NUM_TERMS));
  r.r0.resize(num);
  r.history_rows = a.history_every > 0 ? a.steps / a.history_every : 0;
  r.history.resize(size_t(num * r.history_rows * (1 + GRASPD_NUM_TERMS + 7 + nd)));
  Progress prog{!a.quiet && isatty(2)};
  if (!a.quiet && !prog.on)
    std::fprintf(stderr, "synthesising %lld grasps x %lld steps (%lld contact points, %s disturbances)\n", num,
                 a.steps, (long long)np, a.disturbances.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  const graspd_status st = graspd_synthesize(hand.get(), sdf.get(), &frame, open_q.data(), &setup, &so, num,
                                             r.seeds.data(), r.params.data(), int64_t(r.params.size()),
                                             r.terms.data(), r.r0.data(), r.history_rows ? r.history.data() : nullptr,
                                             int64_t(r.history.size()), progress_cb, &prog);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (st != GRASPD_OK) return fail("synth", "synthesis failed");
  // Pre-grasp and squeeze of every grasp (docs/method.md#pre-grasp-and-squeeze).
  std::vector<double> base(size_t(num * 7)), q(size_t(num * nd));
  for (long long k = 0; k < num; ++k) {
    const double* x = r.params.data() + k * r.n;
    std::copy(x, x + 7, base.begin() + k * 7);
    std::copy(x + 7, x + 7 + nd, q.begin() + k * nd);
  }
  r.pregrasp.resize(q.size());
  r.squeeze.resize(q.size());
  r.open_fraction.resize(size_t(num));
  r.depth.resize(size_t(num * 2));
  if (graspd_grasp_approach(hand.get(), sdf.get(), &a.approach, num, base.data(), q.data(), r.pregrasp.data(),
                            int64_t(r.pregrasp.size()), r.squeeze.data(), int64_t(r.squeeze.size()),
                            r.open_fraction.data(), r.depth.data()) != GRASPD_OK)
    return fail("synth", "pre-grasp and squeeze poses");
  return 0;
}

}  // namespace graspd_cli
