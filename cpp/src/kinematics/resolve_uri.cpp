#include "kinematics/resolve_uri.hpp"

#include <cstdlib>
#include <filesystem>

#include "common/error.hpp"

namespace graspd {
namespace fs = std::filesystem;

std::vector<std::string> split_package_dirs(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (ch == ':' || ch == ';') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::string resolve_uri(const std::string& uri, const std::string& urdf_dir,
                        const std::vector<std::string>& package_dirs) {
  const std::string pkg_prefix = "package://", file_prefix = "file://";
  if (uri.compare(0, pkg_prefix.size(), pkg_prefix) == 0) {
    const std::string rest = uri.substr(pkg_prefix.size());
    const size_t slash = rest.find('/');
    const std::string pkg = rest.substr(0, slash);
    const std::string sub = slash == std::string::npos ? "" : rest.substr(slash + 1);
    std::vector<std::string> dirs = package_dirs;
    if (const char* env = std::getenv("ROS_PACKAGE_PATH"))
      for (auto& d : split_package_dirs(env)) dirs.push_back(d);
    // Installed description packages: ROS 2 / CMake prefixes and the system share folders.
    for (const char* var : {"AMENT_PREFIX_PATH", "CMAKE_PREFIX_PATH"})
      if (const char* env = std::getenv(var))
        for (auto& d : split_package_dirs(env)) dirs.push_back(d);
    dirs.push_back("/usr/local/share");
    dirs.push_back("/usr/share");
    std::vector<std::string> tried;
    for (const auto& d : dirs) {
      // d may be the package itself, a folder holding the package, or a share/ folder.
      const fs::path cands[] = {fs::path(d) / sub, fs::path(d) / pkg / sub, fs::path(d) / "share" / pkg / sub};
      for (const auto& c : cands) {
        if (c == cands[0] && fs::path(d).filename() != pkg) continue;
        tried.push_back(c.string());
        std::error_code ec;
        if (fs::is_regular_file(c, ec)) return c.string();
      }
    }
    // Last resort: the package folder next to or above the URDF (common layout).
    for (fs::path p = fs::path(urdf_dir); !p.empty(); p = p.parent_path()) {
      std::error_code ec;
      if (p.filename() == pkg && fs::is_regular_file(p / sub, ec)) return (p / sub).string();
      if (fs::is_regular_file(p / pkg / sub, ec)) return (p / pkg / sub).string();
      if (p == p.parent_path()) break;
    }
    std::string msg = "cannot resolve '" + uri + "': package '" + pkg + "' not found";
    if (tried.empty()) msg += " (no package_dirs given and ROS_PACKAGE_PATH unset)";
    else msg += " (looked in " + std::to_string(dirs.size()) + " package dirs)";
    fail(GRASPD_ERR_IO, msg);
  }
  std::string path = uri;
  if (path.compare(0, file_prefix.size(), file_prefix) == 0) path = path.substr(file_prefix.size());
  fs::path p(path);
  if (p.is_relative() && !urdf_dir.empty()) p = fs::path(urdf_dir) / p;
  return p.string();
}

}  // namespace graspd
