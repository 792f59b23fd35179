#include "cli_common.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <vector>

#include <unistd.h>

namespace graspd_cli {

bool parse_double(const char* s, double* out) {
  if (!s || !*s) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (end == s || *end != 0 || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parse_int(const char* s, long long* out, long long lo, long long hi) {
  if (!s || !*s) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s, &end, 10);
  if (end == s || *end != 0 || errno == ERANGE || v < lo || v > hi) return false;
  *out = v;
  return true;
}

int fail(const char* cmd, const char* what) {
  std::fprintf(stderr, "graspd_cli%s%s: %s: %s\n", cmd ? " " : "", cmd ? cmd : "", what, graspd_last_error());
  return 1;
}

bool warn_cannot_close(const char* cmd, const graspd_hand* hand, int64_t nd) {
  std::vector<int32_t> role(size_t(std::max<int64_t>(nd, 1)));
  if (graspd_hand_inferred(hand, nullptr, 0, role.data(), int64_t(role.size()), nullptr, 0, nullptr, nullptr) !=
      GRASPD_OK)
    return false;
  return warn_cannot_close(cmd, role.data(), nd);
}

bool warn_cannot_close(const char* cmd, const int32_t* role, int64_t nd) {
  for (int64_t j = 0; j < nd; ++j)
    if (role[j] == GRASPD_DOF_CLOSE) return false;
  std::fprintf(stderr,
               "graspd_cli %s: warning: the hand has no joint that closes it (%lld degree%s of freedom, none "
               "bringing a fingertip toward the others): synthesis can only press its rigid links against the object; "
               "are its finger joints fixed in the URDF, or is the base link past the finger joints (a link of a "
               "finger, not the palm)?\n",
               cmd, static_cast<long long>(nd), nd == 1 ? "" : "s");
  return true;
}

int usage_error(const char* cmd, const std::string& msg) {
  std::fprintf(stderr, "graspd_cli%s%s: %s\n(run 'graspd_cli%s%s --help' for usage)\n", cmd ? " " : "",
               cmd ? cmd : "", msg.c_str(), cmd ? " " : "", cmd ? cmd : "");
  return 2;
}

std::string absolute_path(const std::string& p) {
  if (!p.empty() && p[0] == '/') return p;
  char cwd[4096];
  return std::string(getcwd(cwd, sizeof cwd) ? cwd : ".") + "/" + p;
}

}  // namespace graspd_cli
