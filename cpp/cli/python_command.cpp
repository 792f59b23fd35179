// graspd_cli eval / fuse / export: the commands the Python package implements, run with the interpreter
// that owns this binary's package (docs/cli.md#python-commands):
//   1. $GRASPD_PYTHON (the Python front door, `python -m graspd`, sets it to itself);
//   2. the binary sits in <prefix>/lib/pythonX.Y/{site,dist}-packages/graspd/: <prefix>/bin/pythonX.Y
//      (or python3), the interpreter of that environment;
//   3. graspd_cli.python next to the binary: the interpreter recorded when it was installed
//      (the wheel build writes it; a C++ install with -DGRASPD_PYTHON_EXECUTABLE=... too);
//   4. none of these: a message that says what to install or set.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "commands.hpp"

#ifndef GRASPD_SOURCE_DIR
#define GRASPD_SOURCE_DIR "<graspd source tree>"
#endif

namespace graspd_cli {

namespace {
std::string self_exe() {
  std::vector<char> buf(4096);
  const ssize_t n = readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  return n > 0 ? std::string(buf.data(), size_t(n)) : std::string();
}

std::string dir_of(const std::string& p) {
  const size_t s = p.find_last_of('/');
  return s == std::string::npos ? "." : s == 0 ? "/" : p.substr(0, s);
}

std::string name_of(const std::string& p) {
  const size_t s = p.find_last_of('/');
  return s == std::string::npos ? p : p.substr(s + 1);
}

bool is_file(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool is_executable(const std::string& p) { return is_file(p) && access(p.c_str(), X_OK) == 0; }

std::string first_line(const std::string& p) {
  FILE* f = std::fopen(p.c_str(), "r");
  if (!f) return "";
  char buf[4096];
  std::string s = std::fgets(buf, sizeof buf, f) ? buf : "";
  std::fclose(f);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

bool is_site_packages(const std::string& dir) {
  const std::string n = name_of(dir);
  return (n == "site-packages" || n == "dist-packages") && name_of(dir_of(dir)).rfind("python", 0) == 0;
}

int cannot_run(const char* name, const std::string& why) {
  std::fprintf(stderr, "graspd_cli %s: %s\n", name, why.c_str());
  return 1;
}
}  // namespace

int run_python_command(const char* name, int argc, char** argv) {
  const std::string exe = self_exe(), dir = dir_of(exe), parent = dir_of(dir);
  const bool in_package = !exe.empty() && is_file(dir + "/__init__.py");
  std::string py;
  if (const char* env = std::getenv("GRASPD_PYTHON"); env && *env) {
    py = env;
  } else if (in_package && is_site_packages(parent)) {
    const std::string prefix = dir_of(dir_of(dir_of(parent)));
    for (const std::string& c : {prefix + "/bin/" + name_of(dir_of(parent)), prefix + "/bin/python3"})
      if (is_executable(c)) {
        py = c;
        break;
      }
  }
  const std::string record = dir + "/graspd_cli.python";
  if (py.empty() && !exe.empty() && is_file(record)) {
    py = first_line(record);
    if (!is_executable(py))
      return cannot_run(name, "the Python recorded for this graspd_cli at install time (" + record + ": '" + py +
                                  "') is not there any more; reinstall graspd with that environment's pip (or "
                                  "rewrite the file), or set GRASPD_PYTHON=/path/to/python");
  }
  if (py.empty() && in_package)
    return cannot_run(name, std::string(name) + " runs in the graspd Python package at " + dir +
                                ", but no interpreter is recorded for it (" + record +
                                " is missing and the folder is not in a lib/pythonX.Y/site-packages):\n"
                                "  run 'python -m graspd " + name + " ...' with the Python that imports it,\n"
                                "  or set GRASPD_PYTHON=/path/to/python");
  if (py.empty())
    return cannot_run(name, std::string(name) + " is implemented in the graspd Python package (it needs PyBullet, "
                                "SciPy and trimesh), and this graspd_cli (" + (exe.empty() ? std::string("?") : exe) +
                                ") is a C++ install without it. Either\n"
                                "  install the package:  python3 -m pip install " GRASPD_SOURCE_DIR "\n"
                                "  and run:              python3 -m graspd " + name + " ...   (or the graspd_cli "
                                "that pip puts on that environment's PATH)\n"
                                "  or point this binary at a Python that has graspd:  GRASPD_PYTHON=/path/to/python "
                                "graspd_cli " + name + " ...\n"
                                "  (or record one in the build: cmake -DGRASPD_PYTHON_EXECUTABLE=/path/to/python, "
                                "then install again)");
  // A package outside site-packages (a source tree, pip --target): make it the one imported.
  if (in_package && !is_site_packages(parent)) {
    const char* old = std::getenv("PYTHONPATH");
    const std::string path = parent + (old && *old ? ":" + std::string(old) : "");
    setenv("PYTHONPATH", path.c_str(), 1);
  }
  std::vector<char*> args = {const_cast<char*>(py.c_str()), const_cast<char*>("-m"),
                             const_cast<char*>("graspd._commands"), const_cast<char*>(name)};
  for (int i = 0; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execvp(py.c_str(), args.data());
  return cannot_run(name, "could not start '" + py + " -m graspd._commands': " + std::strerror(errno) +
                              " (set GRASPD_PYTHON=/path/to/python)");
}

}  // namespace graspd_cli
