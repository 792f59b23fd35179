#include "synth/terms.hpp"

namespace graspd {

const char* term_name(int k) {
  static const char* const names[kNumTerms] = {"task", "phys", "range", "limit", "inter", "grasp"};
  return k >= 0 && k < kNumTerms ? names[k] : nullptr;
}

}  // namespace graspd
