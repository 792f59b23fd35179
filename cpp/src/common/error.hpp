// Internal error type. Every failure inside the engine throws graspd::Error;
// the C ABI layer (capi/) catches it and turns it into a status code plus the
// thread-local message. Nothing here aborts or exits.
#pragma once
#include <sstream>
#include <stdexcept>
#include <string>

#include "graspd/graspd.h"

namespace graspd {

class Error : public std::runtime_error {
 public:
  Error(graspd_status status, const std::string& msg)
      : std::runtime_error(msg), status_(status) {}
  graspd_status status() const { return status_; }

 private:
  graspd_status status_;
};

// Builds a message from stream-able parts: fail(GRASPD_ERR_IO, "cannot open ", path).
template <typename... Args>
[[noreturn]] void fail(graspd_status status, const Args&... parts) {
  std::ostringstream os;
  (os << ... << parts);
  throw Error(status, os.str());
}

}  // namespace graspd
