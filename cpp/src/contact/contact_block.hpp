// The per-point loops of the hand -> contact pipeline (contact/hand_contact.cpp) over a
// block of one link's points in structure-of-arrays form: the forces (normal penalty with leaky gradient, Coulomb friction: the math of
// contact_force_at / adj_contact_force_at in contact.hpp) and their adjoint. Four points
// at a time in AVX2 + FMA lanes where the CPU has them (chosen at run time), one at a time
// otherwise; the same template serves both (contact/contact_block.inl). Plain data only:
// the AVX2 unit includes nothing else.
#pragma once
#include "common/simd.hpp"

namespace graspd {

struct ContactConsts {
  double r, k_n, k_f, mu;  // ContactParams
  double leak;             // alpha k_n: the leaked normal-force gradient of points not touching
  double v0[3], om[3];     // object twist (v, w) about the origin: point velocity v0 + om x x [m/s, rad/s]
  double aF[3], aT[3];     // adjoint only: adjoint of the wrench (sum f, sum x x f)
};

// n points, every array n entries (positions [m], the SDF sample and, for the adjoint,
// its second-derivative fields as SdfBlockHessian gives them).
struct ContactPoints {
  int n;
  const double *x, *y, *z;
  const double *phi, *gx, *gy, *gz;
  const double *txy, *txz, *tyz, *ex, *ey, *ez, *dist;
  const unsigned char* in;
};

// Forward: forces (n x 3, or null) get each point's force f on the object; phi_out (n, or
// null) gets phi - r; F += sum f, M += sum x x f (the wrench about the origin).
void contact_block(const ContactConsts& c, const ContactPoints& p, double* forces, double* phi_out, double F[3],
                   double M[3], Simd simd = Simd::kAuto);
// Adjoint: from adj_forces (n x 3, or null) and the wrench adjoint (aF, aT), each point's
// dL/dx_i, summed as the link's spatial adjoint: F += sum dL/dx_i, M += sum x_i x dL/dx_i.
// forces_out (n x 3, or null) gets the forward forces.
void adj_contact_block(const ContactConsts& c, const ContactPoints& p, const double* adj_forces, double* forces_out,
                       double F[3], double M[3], Simd simd = Simd::kAuto);

// Whether simd runs the AVX2 path here (kAuto: when the build and the CPU have AVX2 + FMA).
bool contact_block_uses_avx2(Simd simd = Simd::kAuto);

// The four-lane versions (contact_block_avx2.cpp), any n (a tail of fewer than four goes
// one lane at a time).
void contact_block_avx2(const ContactConsts& c, const ContactPoints& p, double* forces, double* phi_out,
                        double F[3], double M[3]);
void adj_contact_block_avx2(const ContactConsts& c, const ContactPoints& p, const double* adj_forces,
                            double* forces_out, double F[3], double M[3]);

}  // namespace graspd
