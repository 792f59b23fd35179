// The SIMD path a kernel runs (contact/contact_block.hpp, synth/relaxed_kernel.hpp). Plain
// data only: the AVX2 units include it.
#pragma once

namespace graspd {

// Which lanes a kernel with a SIMD path runs: kAuto = AVX2 + FMA where the build compiled
// them and the CPU has them, one lane at a time otherwise; kScalar = one lane at a time. A
// per-call argument (the tests run both paths), never state of the library.
enum class Simd { kAuto, kScalar };

}  // namespace graspd
