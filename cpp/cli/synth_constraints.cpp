// graspd_cli synth: whether each grasp met the MDMM constraints, the warning and the count.
#include <cstdio>
#include <string>

#include "synth.hpp"

namespace graspd_cli {

void constraint_status(const SynthRun& r, int64_t k, ConstraintStatus out[kNumConstraints]) {
  const double* t = r.terms.data() + GRASPD_NUM_TERMS * k;
  const int task = r.relaxed ? GRASPD_TERM_TASK : GRASPD_TERM_GRASP;
  // The bounds as synthesize.cpp's Mdmm sets them (c_task / v_ref, c_limit).
  out[0] = {"task", graspd_term_name(task), t[task], r.c_task / r.v_ref, false};
  out[1] = {"limit", graspd_term_name(GRASPD_TERM_LIMIT), t[GRASPD_TERM_LIMIT], r.c_limit, false};
  for (int c = 0; c < kNumConstraints; ++c) out[c].met = out[c].value - out[c].bound <= 0;
}

namespace {
// How many grasps of the run met each constraint, and of those that missed it the one
// closest to its bound.
void count_met(const SynthRun& r, int64_t met[kNumConstraints], ConstraintStatus* closest = nullptr) {
  for (int c = 0; c < kNumConstraints; ++c) met[c] = 0;
  bool any[kNumConstraints] = {};
  for (size_t k = 0; k < r.seeds.size(); ++k) {
    ConstraintStatus s[kNumConstraints];
    constraint_status(r, int64_t(k), s);
    for (int c = 0; c < kNumConstraints; ++c) {
      met[c] += s[c].met;
      if (closest && !s[c].met && (!any[c] || s[c].value - s[c].bound < closest[c].value - closest[c].bound)) {
        closest[c] = s[c];
        any[c] = true;
      }
    }
  }
}

std::string g3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}
}  // namespace

std::string constraint_warning(const SynthRun& r) {
  // The same meanings and remedies as graspd.synth's warning (_MISSED).
  static const char* const what[kNumConstraints][2] = {
      {"the object still moves in the synthesis simulations: the grasp may not hold",
       "more --steps, a --hand-spec (palm frame and open pose), more --num to choose from, or a looser --c-task"},
      {"joints end beyond their limits", "a looser --c-limit"}};
  static const char* const names[kNumConstraints] = {"task", "limit"};
  int64_t met[kNumConstraints];
  ConstraintStatus closest[kNumConstraints] = {};
  count_met(r, met, closest);
  const int64_t n = int64_t(r.seeds.size());
  std::string w;
  for (int c = 0; c < kNumConstraints; ++c) {
    if (met[c] == n) continue;
    w += std::string(w.empty() ? "" : "; ") + names[c] + " constraint missed by " + std::to_string(n - met[c]) +
         " of " + std::to_string(n) + " grasps (closest: " + closest[c].term + " " + g3(closest[c].value) +
         " against a bound of " + g3(closest[c].bound) + "; " + what[c][0] + "; try " + what[c][1] + ")";
  }
  return w;
}

std::string constraint_summary(const SynthRun& r) {
  int64_t met[kNumConstraints];
  count_met(r, met);
  const std::string n = std::to_string(r.seeds.size());
  return "task constraint met by " + std::to_string(met[0]) + " of " + n + " grasps, limit constraint by " +
         std::to_string(met[1]) + " of " + n;
}

}  // namespace graspd_cli
