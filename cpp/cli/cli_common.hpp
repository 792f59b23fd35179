// What every graspd_cli command shares: argument parsing, error reporting, handle ownership.
#pragma once

#include <graspd/graspd.h>

#include <cstdint>
#include <memory>
#include <string>

namespace graspd_cli {

// A finite double: the whole of s is a number and it is neither NaN nor inf.
bool parse_double(const char* s, double* out);

// An integer of [lo, hi]: the whole of s is a base-10 integer inside the range.
bool parse_int(const char* s, long long* out, long long lo = INT64_MIN, long long hi = INT64_MAX);

// The library's error: "graspd_cli[ cmd]: what: <graspd_last_error()>" on stderr; returns 1.
int fail(const char* cmd, const char* what);

// A usage error: the message and where the help is, on stderr; returns 2.
int usage_error(const char* cmd, const std::string& msg);

// A hand none of whose dofs has the role close: one warning line on stderr, "graspd_cli CMD:
// warning: ..." (graspd.synth.cannot_close, the same rule and words); true when it warned.
// role: the nd roles of graspd_hand_inferred, or the hand to infer them from.
bool warn_cannot_close(const char* cmd, const int32_t* role, int64_t nd);
bool warn_cannot_close(const char* cmd, const graspd_hand* hand, int64_t nd);

// The options of one command, read left to right: value() hands out the argument after the
// current option (nullptr when there is none), so "--x" at the end is caught as missing.
class ArgCursor {
 public:
  ArgCursor(int argc, char** argv) : argc_(argc), argv_(argv) {}
  bool done() const { return i_ >= argc_; }
  std::string next() { return argv_[i_++]; }
  const char* value() { return i_ < argc_ ? argv_[i_++] : nullptr; }

 private:
  int argc_;
  char** argv_;
  int i_ = 0;
};

// Owning handles: destroyed on every path out of a command.
struct HandDeleter {
  void operator()(graspd_hand* h) const { graspd_hand_destroy(h); }
};
struct SdfDeleter {
  void operator()(graspd_sdf* s) const { graspd_sdf_destroy(s); }
};
struct MeshDeleter {
  void operator()(graspd_mesh* m) const { graspd_mesh_destroy(m); }
};
using HandPtr = std::unique_ptr<graspd_hand, HandDeleter>;
using SdfPtr = std::unique_ptr<graspd_sdf, SdfDeleter>;
using MeshPtr = std::unique_ptr<graspd_mesh, MeshDeleter>;

// An absolute version of a path (relative paths joined to the working directory).
std::string absolute_path(const std::string& p);

}  // namespace graspd_cli
