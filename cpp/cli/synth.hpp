// graspd_cli synth in three steps: parse the options, run the synthesis, write the grasp file
// (cmd_synth.cpp composes them).
#pragma once

#include <graspd/graspd.h>

#include <cstdint>
#include <string>
#include <vector>

namespace graspd_cli {

// The library's defaults (graspd_synth_options_default, graspd_contact_params_default).
inline graspd_synth_options synth_options_default() {
  graspd_synth_options o;
  graspd_synth_options_default(&o);
  return o;
}
inline graspd_hand_options hand_options_default() {
  graspd_hand_options o;
  graspd_hand_options_default(&o);
  return o;
}
inline graspd_approach_options approach_options_default() {
  graspd_approach_options o;
  graspd_approach_options_default(&o);
  return o;
}
inline graspd_contact_params contact_params_default() {
  graspd_contact_params p;
  graspd_contact_params_default(&p);
  return p;
}

// Object mass [kg] the synthesis simulations assume (docs/method.md#object-mass): the CLI's
// one copy (Python's is graspd.synth.SYNTH_MASS; the C ABI holds none).
constexpr double kSynthMass = 2.0;

// The command line of `graspd_cli synth` (defaults as in its --help, which prints these).
struct SynthArgs {
  std::string urdf, base_link, hand_spec, package_dirs, mesh, out;
  std::string disturbances = graspd_disturbance_name(0);  // the library's first set: its default
  double scale = 1, mass = kSynthMass, alpha = contact_params_default().alpha;
  long long num = 10, steps = synth_options_default().steps, seed = 0, threads = 0, resolution = 256, points = 3000,
            history_every = synth_options_default().history_every;
  bool relaxed = true, coarse_to_fine = synth_options_default().coarse_to_fine != 0, quiet = false;
  double lr_pose = synth_options_default().lr_pose, lr_force = synth_options_default().lr_force;
  double c_task = synth_options_default().c_task, c_limit = synth_options_default().c_limit;
  long long candidates = synth_options_default().candidates;
  double candidate_fraction = synth_options_default().candidate_fraction;
  long long finalists = synth_options_default().finalists;
  long long object_points = synth_options_default().object_points;
  double object_margin = synth_options_default().object_margin;
  double approach_distance = synth_options_default().approach_distance;
  graspd_approach_options approach = approach_options_default();  // pre-grasp and squeeze
  // Self-collision pair edits as the C ABI takes them ("a,b;c,d", docs/kinematics.md) and the
  // margin [m]; the grasp file records them so that evaluation loads the same hand.
  std::string extra_collision_pairs, remove_collision_pairs;
  double self_collision_margin = hand_options_default().self_collision_margin;
};

// Parses argv into *args: 0 to go on, else the exit status (usage errors 2; --help 0 with
// *help set).
int parse_synth_args(int argc, char** argv, SynthArgs* args, bool* help);

// The --help text (lists the disturbance sets of the library).
std::string synth_usage();

// What a synthesis produced, copied out of the library (no handles).
struct SynthRun {
  std::vector<std::string> dof_names;  // (nd)
  int64_t num_contact_points = 0;
  int64_t n = 0;                       // parameters per grasp (7 + nd + forces)
  std::vector<uint64_t> seeds;         // (N)
  std::vector<double> params;          // (N x n): base position [m], quaternion xyzw, joints, ...
  std::vector<double> terms;           // (N x GRASPD_NUM_TERMS)
  std::vector<double> r0;              // (N) [m]
  double c2f_fraction = 0;             // share of the steps over which r falls from r0 to 0
  int64_t history_rows = 0;            // H
  std::vector<double> history;         // (N x H x (1 + GRASPD_NUM_TERMS + 7 + nd))
  double wall_s = 0;
  bool relaxed = true;
  double v_ref = 1;                    // [m/s] graspd_energy_scales of the set-up
  double c_task = 0, c_limit = 0;      // [m/s], [rad]: the MDMM bounds the run used
  std::vector<double> pregrasp, squeeze;  // (N x nd) [rad or m]: graspd_grasp_approach
  std::vector<double> open_fraction;      // (N)
  std::vector<double> depth;              // (N x 2) [m]: at the pre-grasp, at the grasp
};

// One MDMM constraint of a grasp at its final terms (docs/method.md#optimisation), as
// graspd.synth.constraint_status writes it: "task" is the task term (the grasp term when not
// relaxed) against c_task / v_ref, "limit" the limit term against c_limit; met: value <= bound.
struct ConstraintStatus {
  const char* name;  // "task" or "limit"
  const char* term;  // the loss term it bounds (graspd_term_name)
  double value, bound;
  bool met;
};
constexpr int kNumConstraints = 2;

// The constraints of grasp k of run, in the order task, limit.
void constraint_status(const SynthRun& run, int64_t k, ConstraintStatus out[kNumConstraints]);

// The warning line (empty when every grasp met both) and the summary line ("task constraint
// met by 3 of 10 grasps, limit constraint by 10 of 10") of a run.
std::string constraint_warning(const SynthRun& run);
std::string constraint_summary(const SynthRun& run);

// Loads the hand and object and synthesises; 0 or the exit status after an error message.
int run_synthesis(const SynthArgs& args, SynthRun* run);

// Writes the grasp file (docs/grasp_format.md) to path: "" when written, else why not (a
// non-finite value names its field; nothing is left at path then).
std::string write_grasp_file(const std::string& path, const SynthArgs& args, const SynthRun& run);

}  // namespace graspd_cli
