// The synthesis objective of one grasp (docs/method.md): the relaxed task loss with
// prescribed normal forces, the physics-violation loss, the paper's L_grasp (for the
// ablation without relaxation) and the heuristic losses; forward and adjoint together.
#pragma once
#include <vector>

#include "common/simd.hpp"
#include "contact/grasp_metric.hpp"
#include "synth/terms.hpp"

namespace graspd {

struct EnergySetup {
  ContactParams contact;  // k_n, k_f, mu, alpha; r is the coarse-to-fine radius [m]
  SimParams sim;          // dt, mass, com, inertia, the M initial twists (v_com, w)
  bool relaxed = true;    // parameters carry the prescribed forces lambda (np)
  // Object surface points tested against the links' SDFs in L_inter (contact/hand_contact.hpp;
  // empty: none, only self-collision). graspd::synthesize fills them (SynthOptions::object_points).
  ObjectPoints object;
  // Reference scales, set by finish(): v_ref = largest initial |v_com| [m/s] (or length x
  // largest |w|), F_ref = mass v_ref / dt [N], the force that stops the object in one step.
  double v_ref = 1, F_ref = 1;
  void finish();
};

// Parameter vector of one grasp (n_params = 7 + nd [+ np when relaxed]):
//   [0, 3)        base position [m], object frame
//   [3, 7)        base orientation, quaternion (x, y, z, w), need not be unit
//   [7, 7+nd)     joint positions [rad or m]
//   [7+nd, +np)   prescribed normal-force magnitudes lambda_i >= 0 [N]
// Friction evaluations per point: the simulations other than at rest, an opposite pair
// ((v, w) and (-v, -w)) counting once. At most kMaxSimGroups (16): EnergySetup users check.
int energy_num_sim_groups(const SimParams& sim);

inline int energy_num_params(const HandModel& h, const EnergySetup& s) {
  return 7 + h.num_dofs() + (s.relaxed ? h.num_points() : 0);
}

// The contact points of one evaluation in structure-of-arrays form, padded to a multiple
// of 4 with points that contribute nothing (synth/relaxed_kernel.hpp).
struct EnergyPoints {
  int n = 0, n_pad = 0;
  std::vector<double> buf;
  std::vector<unsigned char> in;  // (n_pad) in-grid flags of the samples
  // (n_pad) each, into buf: positions [m]; SDF value [m], gradient, second-derivative
  // fields; lambda [N]; the adjoint's outputs d/dlambda, d/dx.
  double *x, *y, *z, *phi, *gx, *gy, *gz, *txy, *txz, *tyz, *ex, *ey, *ez, *dist, *lam, *adj_lam, *ax, *ay, *az;
  // The points' cells and corner values from the last evaluation (SdfCornerCache), valid
  // for the grid whose values start at cache_of.
  std::vector<int32_t> cell;
  std::vector<float> corners;
  const float* cache_of = nullptr;
  const HandModel* hand_of = nullptr;  // whose points these arrays are sized for
  void resize(const HandModel& h);
};

// Per-thread scratch, for one hand and one grid: its caches are keyed on their addresses,
// so a work space must not outlive them (callers keep one per call).
struct EnergyWork {
  HandWork hand;
  std::vector<SelfContact> self;  // self-collision contacts of the forward pass
  EnergyPoints pts;               // the points, their samples, for the adjoint
  Simd simd = Simd::kAuto;        // the relaxed kernel's lanes (kScalar: one lane; tests compare both)
};

// terms (kNumTerms): the loss values; only those with need[k] are computed (need may be
// null = all but kTermGrasp unless weights[kTermGrasp] != 0). When grad is not null it
// receives (overwritten, n_params) the gradient of sum_k weights[k] * terms[k].
//   task  = mean_m |final object velocity of simulation m| / v_ref, forces = prescribed
//   phys  = || |f_n(q)| - lambda ||_2 / F_ref over the points (leaky |f_n|)
//   range = || q - (lower + upper) / 2 ||_2 over the bounded joints [rad] (unbounded: none)
//   limit = sum max(q - upper, 0) + max(lower - q, 0)      [rad]
//   inter = || self-collision forces and those of object points inside links ||_2 / F_ref
//   grasp = L_grasp / v_ref (paper sec. 3.4, real contact forces)
// weigh(terms, weights), when given, is called once every needed term is known and before
// any gradient is taken: it may set the weights from the values (MDMM does). Each term is a
// forward + adjoint pair of synth/energy_terms.hpp; grasp_energy composes them.
using EnergyWeigh = void (*)(const double* terms, double* weights, void* user);
void grasp_energy(const HandModel& h, const SdfGrid& g, const EnergySetup& s, const double* params,
                  const double* weights, const bool* need, double* terms, double* grad, EnergyWork& w,
                  EnergyWeigh weigh = nullptr, void* weigh_user = nullptr);

}  // namespace graspd
