// Grasp synthesis (paper sec. 3.5, appendix A.2 and A.7): initialisation, the coarse-to-fine
// schedule, MDMM constraints and Adamax, for a batch of grasps in parallel.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "mesh/mesh.hpp"
#include "synth/energy.hpp"
#include "synth/hand_frame.hpp"

namespace graspd {

struct SynthOptions {
  int64_t steps = 7000;
  double c2f_fraction = 5.0 / 7.0;   // share of the steps over which r falls linearly to 0
  double c2f_margin = 0.01;          // [m] r0 = initial closest hand-object distance - margin
  bool coarse_to_fine = false;       // the paper's schedule; measured worse with the Allegro hand
  double lr_pose = 3e-3;             // Adamax learning rate of base pose and joints
  double lr_force = 1e-2;            // Adamax learning rate of lambda
  double lr_multiplier = 1e-2;       // MDMM multiplier ascent rate (per unit of violation)
  double c_task = 1e-4;              // [m/s] constraint L_task < c_task (L_grasp without relaxation)
  double c_limit = 1e-4;             // [rad] constraint L_limit < c_limit
  double damping = 1.0;              // MDMM damping of both constraints
  double w_range = 1e-2;             // weight of L_range
  double w_inter = 1.0;              // weight of L_inter
  double approach_distance = 0;      // [m] palm centre out along the approach vector (<= 0: auto_approach_distance)
  bool project_limits = true;        // clamp joints into their limits after every step
  int64_t history_every = 0;         // record the terms every k steps (0: never)
  int threads = 0;                   // OpenMP threads of this call (0: the calling thread's default)
  int64_t candidates = 4;            // candidates started per returned grasp; the best after screening goes on
  double candidate_fraction = 0.25;  // share of the steps every candidate runs before the choice
  int64_t finalists = 1;             // candidates that run to the end; the lowest final score wins
  int64_t object_points = 0;         // object surface points L_inter keeps out of the links (0: none;
                                     // 2048 measured, docs/method.md#object-points-inside-the-hand)
  double object_margin = 0.003;      // [m] depth inside a link an object point may reach for free
};

// n points spread over the object's surface (stratified by area over the mesh; without a mesh,
// points of the grid's box projected onto phi = 0), deterministic in seed: the object points of
// L_inter (SynthOptions::object_points).
std::vector<Vec3> object_surface_points(const SdfGrid& g, const TriMesh& surface, int64_t n, uint64_t seed);

// One history row: step, the terms (kNumTerms) at that step, then base (7) and joints (nd).
inline int synth_history_row(const HandModel& h) { return 1 + kNumTerms + 7 + h.num_dofs(); }

struct SynthResult {
  std::vector<double> params;        // final parameters (energy_num_params)
  double terms[kNumTerms] = {};      // at the final parameters, with r = the setup's contact.r
  double r0 = 0;                     // [m] initial coarse-to-fine radius
  std::vector<double> history;       // (steps / history_every) x synth_history_row(h)
  int64_t candidate = 0;             // which of the grasp's candidates it is (0: the seed's own start)
};

// Seed of candidate c of the grasp with `seed` (c = 0: the seed itself).
uint64_t candidate_seed(uint64_t seed, int64_t c);

// What screening ranks candidates by (lower is better): the task term (relaxed) or the grasp
// term, at the last screening step (docs/method.md#candidates: measured the best early
// predictor of holding).
double candidate_score(const double* terms, bool relaxed);

// Initial hand parameters (7 + nd) for one seed: an approach point sampled uniformly (by
// area) on `surface` (or from the SDF when it has no faces), palm normal against the surface
// normal there, a uniform roll about it, the palm centre approach_distance out, joints open.
// rolls > 1 (a gripper: kGripperRolls): that many uniform rolls are drawn and the one whose
// grasp axis (f.finger) crosses the surface's vertices over the shortest extent is kept, so the
// jaws tend to close across the object's narrow side (docs/method.md#initialisation); the first
// draw is the roll of rolls = 1.
void initial_hand_params(const HandModel& h, const SdfGrid& g, const TriMesh& surface, const HandFrame& f,
                         double approach_distance, uint64_t seed, double* params, int rolls = 1);

// Rolls drawn per gripper candidate (initial_hand_params); 1 for a hand.
constexpr int kGripperRolls = 4;

// The rolls initial_hand_params draws for h: kGripperRolls when infer_hand takes it for a
// gripper, else 1 (a few ms: the hand model is inferred).
int initial_rolls(const HandModel& h);

// progress(steps_done, steps_total) is called about every 1% by whichever worker thread
// (the calling thread is one of them) passes the mark, one call at a time, and once more at
// the end (done == total) from the calling thread; returning false cancels (throws
// GRASPD_ERR_CANCELLED; the final call's answer is ignored).
using SynthProgress = std::function<bool(int64_t, int64_t)>;

// N grasps from seeds[0..N): each grasp is optimised on one thread by itself, so its result
// depends only on its seed (never on N, the other seeds or the thread count). With
// candidates = P > 1, grasp k starts P candidates (candidate_seed(seeds[k], c)), runs each
// candidate_fraction x steps, and finishes the F = min(finalists, P) with the lowest
// candidate_score (ties: the lower candidate index); of those, the one with the lowest
// candidate_score at its final parameters is the grasp. progress then counts
// N (P screen + F (steps - screen)) steps.
void synthesize(const HandModel& h, const SdfGrid& g, const TriMesh& surface, const HandFrame& f,
                const EnergySetup& setup, const SynthOptions& o, int64_t N, const uint64_t* seeds,
                std::vector<SynthResult>& out, const SynthProgress& progress);

}  // namespace graspd
