// Mesh URIs of a URDF to file paths: package:// (searched in package folders), file://,
// absolute and relative paths; and the ':'/';'-separated package folder lists.
#pragma once
#include <string>
#include <vector>

namespace graspd {

// "a:b;c" -> {"a", "b", "c"}: ':' and ';' both separate, empty entries are dropped. Used
// for HandOptions::package_dirs from the C ABI and for ROS_PACKAGE_PATH-like variables.
std::vector<std::string> split_package_dirs(const std::string& s);

// package://pkg/rest, file://path, absolute or relative (to urdf_dir) paths -> file path.
// package://pkg/rest is looked up, first match wins, in each folder d of package_dirs, then
// of $ROS_PACKAGE_PATH, $AMENT_PREFIX_PATH, $CMAKE_PREFIX_PATH, /usr/local/share and
// /usr/share, as d/rest (when d is named pkg), d/pkg/rest and d/share/pkg/rest; last, in
// urdf_dir and the folders above it, as the folder named pkg or a pkg/ beside it. Throws
// GRASPD_ERR_IO when no file is found. Other URIs are not checked for existence.
std::string resolve_uri(const std::string& uri, const std::string& urdf_dir,
                        const std::vector<std::string>& package_dirs);

}  // namespace graspd
