// Minimal test harness: TEST(name) { ... } with CHECK / CHECK_NEAR, plus a
// central finite-difference gradient checker. Prints "N passed, N failed".
#pragma once
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace check {

struct Test {
  const char* name;
  void (*fn)();
};
inline std::vector<Test>& registry() {
  static std::vector<Test> r;
  return r;
}
inline int& failures() {
  static int f = 0;
  return f;
}
struct Register {
  Register(const char* n, void (*f)()) { registry().push_back({n, f}); }
};

inline void report(bool ok, const char* file, int line, const std::string& what) {
  if (!ok) {
    ++failures();
    std::printf("    FAILED %s:%d: %s\n", file, line, what.c_str());
  }
}

// Central differences of a scalar function at x; returns max |fd - analytic| /
// max(|analytic|_inf, floor).
inline double fd_relative_error(const std::function<double(const std::vector<double>&)>& f,
                                std::vector<double> x, const std::vector<double>& analytic, double eps,
                                double floor = 1e-12, std::vector<double>* fd_out = nullptr) {
  double maxerr = 0, scale = floor;
  std::vector<double> fd(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double x0 = x[i];
    x[i] = x0 + eps;
    const double fp = f(x);
    x[i] = x0 - eps;
    const double fm = f(x);
    x[i] = x0;
    fd[i] = (fp - fm) / (2 * eps);
    scale = std::max(scale, std::abs(analytic[i]));
  }
  for (size_t i = 0; i < x.size(); ++i) maxerr = std::max(maxerr, std::abs(fd[i] - analytic[i]));
  if (fd_out) *fd_out = fd;
  return maxerr / scale;
}

inline int run_all(const char* suite) {
  int failed_tests = 0;
  for (const auto& t : registry()) {
    const int before = failures();
    std::printf("[ RUN  ] %s.%s\n", suite, t.name);
    std::fflush(stdout);
    t.fn();
    const bool ok = failures() == before;
    if (!ok) ++failed_tests;
    std::printf("[ %s ] %s.%s\n", ok ? " OK " : "FAIL", suite, t.name);
  }
  const int n = int(registry().size());
  std::printf("%d passed, %d failed\n", n - failed_tests, failed_tests);
  return failed_tests == 0 ? 0 : 1;
}

}  // namespace check

#define TEST(name)                                          \
  static void test_##name();                                \
  static check::Register reg_##name(#name, &test_##name);   \
  static void test_##name()
#define CHECK(cond) check::report(bool(cond), __FILE__, __LINE__, #cond)
#define CHECK_MSG(cond, msg) check::report(bool(cond), __FILE__, __LINE__, std::string(#cond) + " -- " + (msg))
#define CHECK_NEAR(a, b, tol)                                                                          \
  do {                                                                                                 \
    const double a_ = (a), b_ = (b);                                                                   \
    check::report(std::abs(a_ - b_) <= (tol), __FILE__, __LINE__,                                      \
                  std::string(#a " ~ " #b ": ") + std::to_string(a_) + " vs " + std::to_string(b_));   \
  } while (0)
#define TEST_MAIN(suite) \
  int main() { return check::run_all(suite); }
