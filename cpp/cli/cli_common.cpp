#include "cli_common.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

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
