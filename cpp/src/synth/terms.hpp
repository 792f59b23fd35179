// The loss terms of the synthesis objective (docs/method.md): their order and names, the one
// table read by the C ABI (GRASPD_TERM_*, graspd_term_name), the CLI and Python.
#pragma once

namespace graspd {

// Loss terms, in this order everywhere (C ABI included).
enum EnergyTerm { kTermTask = 0, kTermPhys, kTermRange, kTermLimit, kTermInter, kTermGrasp, kNumTerms };

// Loss-term name of index k in [0, kNumTerms) ("task", "phys", ...), nullptr outside.
const char* term_name(int k);

}  // namespace graspd
