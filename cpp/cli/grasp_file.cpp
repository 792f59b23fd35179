// graspd_cli synth: the grasp file (docs/grasp_format.md), written with nlohmann-json.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "synth.hpp"

namespace graspd_cli {

namespace {
using Json = nlohmann::ordered_json;  // keys in the order written

// The non-empty fields of `list` between `sep`s.
std::vector<std::string> fields(const std::string& list, char sep) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < list.size()) {
    size_t end = list.find(sep, i);
    if (end == std::string::npos) end = list.size();
    if (end > i) out.push_back(list.substr(i, end - i));
    i = end + 1;
  }
  return out;
}

// "a,b;c,d" (the C ABI's pair list) -> [["a", "b"], ["c", "d"]].
Json link_pairs(const std::string& list) {
  Json out = Json::array();
  for (const std::string& pr : fields(list, ';')) {
    const size_t c = pr.find(',');
    out.push_back(Json::array({pr.substr(0, c), pr.substr(c + 1)}));
  }
  return out;
}

// "d1:d2" (--package-dir joined) -> their absolute paths.
Json folders(const std::string& list) {
  Json out = Json::array();
  for (const std::string& d : fields(list, ':')) out.push_back(absolute_path(d));
  return out;
}

Json numbers(const double* x, int64_t n) {
  Json a = Json::array();
  for (int64_t i = 0; i < n; ++i) a.push_back(x[i]);
  return a;
}

// The first non-finite number in j, named by its path ("grasps[3].losses.grasp is not
// finite (nan)"), or "".
std::string first_non_finite(const Json& j, const std::string& where) {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    return std::isfinite(v) ? "" : where + " is not finite (" + (std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf") + ")";
  }
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string bad = first_non_finite(it.value(), where.empty() ? it.key() : where + "." + it.key());
      if (!bad.empty()) return bad;
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) {
      const std::string bad = first_non_finite(j[i], where + "[" + std::to_string(i) + "]");
      if (!bad.empty()) return bad;
    }
  }
  return "";
}

Json history_of(const SynthArgs& a, const SynthRun& r, int64_t k) {
  const int64_t nd = int64_t(r.dof_names.size()), H = r.history_rows, row = 1 + GRASPD_NUM_TERMS + 7 + nd;
  Json names = Json::array({"step"});
  for (int t = 0; t < GRASPD_NUM_TERMS; ++t) names.push_back(graspd_term_name(t));
  Json values = Json::array(), base = Json::array(), joints = Json::array();
  for (int64_t h = 0; h < H; ++h) {
    const double* hr = r.history.data() + (k * H + h) * row;
    values.push_back(numbers(hr, 1 + GRASPD_NUM_TERMS));
    base.push_back(numbers(hr + 1 + GRASPD_NUM_TERMS, 7));
    joints.push_back(numbers(hr + 1 + GRASPD_NUM_TERMS + 7, nd));
  }
  return Json{{"every", a.history_every}, {"terms", names}, {"values", values}, {"base_pose", base},
              {"joint_positions", joints}};
}

Json grasp_file(const SynthArgs& a, const SynthRun& r) {
  Json hand{{"urdf", absolute_path(a.urdf)}};
  if (!a.base_link.empty()) hand["base_link"] = a.base_link;
  hand["geometry"] = "collision";
  // What else loads this hand as synthesis had it (graspd.evaluate reads the same keys).
  if (!a.package_dirs.empty()) hand["package_dirs"] = folders(a.package_dirs);
  if (!a.extra_collision_pairs.empty()) hand["extra_collision_pairs"] = link_pairs(a.extra_collision_pairs);
  if (!a.remove_collision_pairs.empty()) hand["remove_collision_pairs"] = link_pairs(a.remove_collision_pairs);
  hand["self_collision_margin"] = a.self_collision_margin;
  Json doc{{"format", "graspd-grasps"},
           {"version", 2},
           {"hand", hand},
           {"object", {{"mesh", absolute_path(a.mesh)}, {"scale", a.scale}}},
           {"synthesis",
            {{"steps", a.steps}, {"relaxed", a.relaxed}, {"coarse_to_fine", a.coarse_to_fine}, {"alpha", a.alpha},
             {"disturbances", a.disturbances}, {"mass", a.mass}, {"contact_points", r.num_contact_points},
             {"wall_s", r.wall_s}}}};
  Json grasps = Json::array();
  const int64_t nd = int64_t(r.dof_names.size());
  for (size_t k = 0; k < r.seeds.size(); ++k) {
    const double* x = r.params.data() + r.n * int64_t(k);
    Json joints = Json::object(), losses = Json::object();
    for (int64_t j = 0; j < nd; ++j) joints[r.dof_names[j]] = x[7 + j];
    for (int t = 0; t < GRASPD_NUM_TERMS; ++t) losses[graspd_term_name(t)] = r.terms[GRASPD_NUM_TERMS * k + t];
    // The same per-grasp record as graspd.synthesize's (Grasp.extra).
    Json g{{"id", "seed" + std::to_string(r.seeds[k])},
           {"seed", r.seeds[k]},
           {"base_position", numbers(x, 3)},
           {"base_quaternion_xyzw", numbers(x + 3, 4)},
           {"joint_positions", joints},
           {"losses", losses},
           {"synthesis",
            {{"steps", a.steps}, {"relaxed", a.relaxed}, {"coarse_to_fine", a.coarse_to_fine},
             {"leaky", a.alpha > 0}, {"disturbances", a.disturbances}, {"r0", r.r0[k]},
             {"c2f_fraction", r.c2f_fraction},
             {"wall_s_batch", r.wall_s},
             {"candidates", a.candidates},
             {"candidate_fraction", a.candidate_fraction},
             {"finalists", a.finalists},
             {"object_points", a.object_points},
             {"object_margin", a.object_margin},
             {"contact_r", 0.0}}}};  // the contact model's standing offset: the CLI keeps the default
    ConstraintStatus cs[kNumConstraints];
    constraint_status(r, int64_t(k), cs);
    Json constraints = Json::object();
    for (const ConstraintStatus& c : cs)
      constraints[c.name] = Json{{"term", c.term}, {"value", c.value}, {"bound", c.bound}, {"met", c.met}};
    g["constraints"] = std::move(constraints);
    Json pre = Json::object(), squeeze = Json::object();
    for (int64_t j = 0; j < nd; ++j) {
      pre[r.dof_names[j]] = r.pregrasp[k * nd + j];
      squeeze[r.dof_names[j]] = r.squeeze[k * nd + j];
    }
    g["pregrasp_joint_positions"] = std::move(pre);
    g["squeeze_joint_positions"] = std::move(squeeze);
    g["approach"] = Json{{"open_fraction", r.open_fraction[k]}, {"depth_pregrasp_m", r.depth[2 * k]},
                         {"depth_grasp_m", r.depth[2 * k + 1]}, {"open_min", a.approach.open_min},
                         {"open_step", a.approach.open_step}, {"clearance", a.approach.clearance},
                         {"squeeze", a.approach.squeeze}, {"squeeze_travel", a.approach.squeeze_travel}};
    if (r.history_rows) g["history"] = history_of(a, r, int64_t(k));
    grasps.push_back(std::move(g));
  }
  doc["grasps"] = std::move(grasps);
  return doc;
}
}  // namespace

std::string write_grasp_file(const std::string& path, const SynthArgs& args, const SynthRun& run) {
  const size_t N = run.seeds.size(), nd = run.dof_names.size();
  if (run.pregrasp.size() != N * nd || run.squeeze.size() != N * nd || run.open_fraction.size() != N ||
      run.depth.size() != 2 * N)
    return "internal error: the run lacks pre-grasp and squeeze poses for some grasps; nothing written";
  const Json doc = grasp_file(args, run);
  const std::string bad = first_non_finite(doc, "");
  if (!bad.empty())
    return "refusing to write '" + path + "': " + bad;
  // Doubles print in their shortest round-trip form (std::numeric_limits<double>::max_digits10
  // at most): load_grasps reads back the very same values.
  const std::string text = doc.dump(2) + "\n";
  const std::string tmp = path + ".partial";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) return "cannot write '" + path + "': " + std::strerror(errno);
    f << text;
    f.close();
    if (!f) {
      std::remove(tmp.c_str());
      return "error writing '" + path + "'";
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    return "cannot write '" + path + "': " + why;
  }
  return "";
}

}  // namespace graspd_cli
