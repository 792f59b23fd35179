// The per-point loops of the relaxed objective (synth/energy.cpp, docs/method.md), over
// structure-of-arrays point data: the forward sums and, given their adjoints, the
// per-point gradients. Four points at a time in AVX2 lanes where the CPU has them
// (chosen at run time), one at a time otherwise; the same template serves both
// (synth/relaxed_kernel.inl). Plain data only: the AVX2 unit includes nothing else.
#pragma once
#include "common/simd.hpp"

namespace graspd {

constexpr int kMaxSimGroups = 16;

// Simulations grouped by how friction enters (see group_sims in energy.cpp): each group
// is one friction evaluation at the initial velocity v + w x r of a point at r from the
// centre of mass.
struct RelaxedGroup {
  double v[3], w[3];  // [m/s], [rad/s]
  bool spin;          // w != 0
};

struct RelaxedConsts {
  double r, k_n, k_f, mu, alpha;  // ContactParams
  double inv_F;                   // 1 / F_ref [1/N]
  double com[3];                  // centre of mass [m]
  int num_groups;
  RelaxedGroup groups[kMaxSimGroups];
};

// n points, n a multiple of 4: the caller pads with points that contribute nothing
// (lam = 0 and phi = +large). Every array has n entries.
struct RelaxedPoints {
  int n;
  const double *x, *y, *z;          // positions, object frame [m]
  const double *phi, *gx, *gy, *gz; // SDF value [m] and gradient at the points
  const double* lam;                // prescribed normal-force magnitudes [N]
  // Second-derivative fields of the samples (SdfBlockHessian), for the adjoint only.
  const double *txy, *txz, *tyz, *ex, *ey, *ez, *dist;
  const unsigned char* in;
};

// Forward sums: S2 = sum_i ((|f_n,i| - lam_i) / F_ref)^2; Fn, Tn = the prescribed normal
// forces -lam_i n_i and their torques about com; F[k], T[k] = group k's friction force and
// torque (for group k's first simulation; its opposite sees minus them).
struct RelaxedSums {
  double S2;
  double Fn[3], Tn[3];
  double F[kMaxSimGroups][3], T[kMaxSimGroups][3];
};

// Adjoint inputs: ge_scale = w_phys / L_phys (so d(w_phys L_phys)/de_i = ge_scale e_i, with
// e_i = (|f_n,i| - lam_i) / F_ref); SA, SB = sums over the simulations of the adjoints of
// their net force and torque; gA[k], gB[k] = those of group k's friction (for a pair, the
// difference of its two simulations' adjoints).
struct RelaxedAdjoint {
  double ge_scale;
  double SA[3], SB[3];
  double gA[kMaxSimGroups][3], gB[kMaxSimGroups][3];
};

// Outputs (n each, overwritten): adj_lam = dL/dlam_i, ax, ay, az = dL/dx_i.
void relaxed_sums(const RelaxedConsts& c, const RelaxedPoints& p, RelaxedSums& out, Simd simd = Simd::kAuto);
void adj_relaxed_sums(const RelaxedConsts& c, const RelaxedPoints& p, const RelaxedAdjoint& a, double* adj_lam,
                      double* ax, double* ay, double* az, Simd simd = Simd::kAuto);

// Whether simd runs the AVX2 path here (kAuto: when the build and the CPU have AVX2 + FMA).
bool relaxed_kernel_uses_avx2(Simd simd = Simd::kAuto);

// The four-lane versions (relaxed_kernel_avx2.cpp): n a multiple of 4.
void relaxed_sums_avx2(const RelaxedConsts& c, const RelaxedPoints& p, RelaxedSums& out);
void adj_relaxed_sums_avx2(const RelaxedConsts& c, const RelaxedPoints& p, const RelaxedAdjoint& a, double* adj_lam,
                           double* ax, double* ay, double* az);

}  // namespace graspd
