// graspd_cli's pieces: the argument parsers, the grasp-file writer (full precision, the
// documented fields, no non-finite value written and no partial file left).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "check.hpp"
#include "cli_common.hpp"
#include "synth.hpp"

using namespace graspd_cli;

namespace {
bool exists(const std::string& p) { return std::ifstream(p).good(); }

nlohmann::json read_json(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return nlohmann::json::parse(ss.str());
}

// Two grasps of a two-dof hand with awkward doubles, three history rows each.
void example(SynthArgs* a, SynthRun* r) {
  a->urdf = "/hands/h.urdf";
  a->mesh = "/objects/o.obj";
  a->out = "g.json";
  a->steps = 30;
  a->history_every = 10;
  r->dof_names = {"j0", "j1"};
  r->num_contact_points = 500;
  r->n = 7 + 2 + 5;
  r->seeds = {7, 8};
  r->params.resize(2 * r->n);
  for (size_t i = 0; i < r->params.size(); ++i) r->params[i] = std::sin(1.0 + double(i)) / 3.0 * std::pow(10.0, -double(i % 7));
  r->terms.resize(2 * GRASPD_NUM_TERMS);
  for (size_t i = 0; i < r->terms.size(); ++i) r->terms[i] = 0.1 + 1e-17 * double(i) + 1.0 / 3.0 * double(i);
  r->r0 = {0.012345678901234567, 0.1};
  r->history_rows = 3;
  r->history.resize(2 * 3 * (1 + GRASPD_NUM_TERMS + 7 + 2));
  for (size_t i = 0; i < r->history.size(); ++i) r->history[i] = std::cos(double(i)) * 1e-3;
  r->wall_s = 1.5;
  r->pregrasp = {0.1, 0.2, 0.30000000000000004, 0.4};
  r->squeeze = {0.5, 1.0 / 3.0, 0.7, 0.8};
  r->open_fraction = {0.1, 0.45};
  r->depth = {0.0, 1e-3, 2.5e-4, 0.0};
}
}  // namespace

TEST(parse_double_is_finite_and_whole) {
  double v = -1;
  CHECK(parse_double("0.25", &v) && v == 0.25);
  CHECK(parse_double("-1e-3", &v) && v == -1e-3);
  v = 7;
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "1e999", "", "1.5x", "x", " "}) {
    CHECK_MSG(!parse_double(bad, &v), bad);
  }
  CHECK(v == 7);  // untouched on failure
  CHECK(!parse_double(nullptr, &v));
}

TEST(parse_int_checks_range_and_form) {
  long long n = -1;
  CHECK(parse_int("42", &n) && n == 42);
  CHECK(parse_int("0", &n, 0, 10) && n == 0);
  CHECK(!parse_int("-1", &n, 0));
  CHECK(!parse_int("11", &n, 0, 10));
  CHECK(!parse_int("4.5", &n));
  CHECK(!parse_int("99999999999999999999", &n));  // out of long long
  CHECK(!parse_int("", &n) && !parse_int(nullptr, &n));
  CHECK(n == 0);
}

TEST(synth_args_defaults_and_errors) {
  SynthArgs a;
  bool help = false;
  const char* ok[] = {"--hand", "h.urdf", "--object", "o.obj", "--out", "g.json", "--disturbances", "axes+spin",
                      "--alpha", "0.2", "--num", "3"};
  CHECK(parse_synth_args(12, const_cast<char**>(ok), &a, &help) == 0 && !help);
  CHECK(a.disturbances == "axes+spin" && a.alpha == 0.2 && a.num == 3 && a.steps == 7000 && a.mass == 2.0);
  graspd_synth_options so;
  graspd_synth_options_default(&so);
  CHECK(a.lr_pose == so.lr_pose && a.lr_force == so.lr_force);
  CHECK(a.c_task == so.c_task && a.c_limit == so.c_limit);
  // Every disturbance set of the library is accepted; an unknown one is a usage error.
  for (int64_t i = 0; const char* name = graspd_disturbance_name(i); ++i) {
    SynthArgs b;
    const char* argv[] = {"--hand", "h", "--object", "o", "--out", "g", "--disturbances", name};
    CHECK_MSG(parse_synth_args(8, const_cast<char**>(argv), &b, &help) == 0 && b.disturbances == name, name);
  }
  SynthArgs c;
  const char* unknown[] = {"--hand", "h", "--object", "o", "--out", "g", "--disturbances", "spin"};
  CHECK(parse_synth_args(8, const_cast<char**>(unknown), &c, &help) == 2);
  const char* nan_alpha[] = {"--hand", "h", "--object", "o", "--out", "g", "--alpha", "nan"};
  CHECK(parse_synth_args(8, const_cast<char**>(nan_alpha), &c, &help) == 2);
  const char* bad_travel[] = {"--hand", "h", "--object", "o", "--out", "g", "--squeeze-travel", "-0.01"};
  CHECK(parse_synth_args(8, const_cast<char**>(bad_travel), &c, &help) == 2);
  SynthArgs d;
  const char* travel[] = {"--hand", "h", "--object", "o", "--out", "g", "--squeeze-travel", "0.03"};
  CHECK(parse_synth_args(8, const_cast<char**>(travel), &d, &help) == 0 && d.approach.squeeze_travel == 0.03);
  const char* missing[] = {"--hand", "h", "--object"};
  CHECK(parse_synth_args(3, const_cast<char**>(missing), &c, &help) == 2);
  CHECK(synth_usage().find("axes | axes+spin | paper | diagonals") != std::string::npos);
}

TEST(grasp_file_round_trips_every_double) {
  SynthArgs a;
  SynthRun r;
  example(&a, &r);
  const std::string path = "test_cli_grasps.json";
  std::remove(path.c_str());
  CHECK(write_grasp_file(path, a, r).empty());
  const nlohmann::json d = read_json(path);
  CHECK(d["format"] == "graspd-grasps" && d["version"] == 2);
  CHECK(d["hand"]["urdf"] == "/hands/h.urdf" && d["object"]["mesh"] == "/objects/o.obj");
  CHECK(d["object"]["scale"].get<double>() == 1.0);
  CHECK(d["grasps"].size() == 2);
  for (int k = 0; k < 2; ++k) {
    const auto& g = d["grasps"][k];
    const double* x = r.params.data() + r.n * k;
    CHECK(g["id"] == "seed" + std::to_string(r.seeds[k]) && g["seed"].get<uint64_t>() == r.seeds[k]);
    for (int i = 0; i < 3; ++i) CHECK(g["base_position"][i].get<double>() == x[i]);
    for (int i = 0; i < 4; ++i) CHECK(g["base_quaternion_xyzw"][i].get<double>() == x[3 + i]);
    CHECK(g["joint_positions"]["j0"].get<double>() == x[7] && g["joint_positions"]["j1"].get<double>() == x[8]);
    for (int t = 0; t < GRASPD_NUM_TERMS; ++t)
      CHECK(g["losses"][graspd_term_name(t)].get<double>() == r.terms[GRASPD_NUM_TERMS * k + t]);
    CHECK(g["synthesis"]["r0"].get<double>() == r.r0[k] && g["synthesis"]["leaky"] == true);
    CHECK(g["pregrasp_joint_positions"]["j1"].get<double>() == r.pregrasp[2 * k + 1]);
    CHECK(g["squeeze_joint_positions"]["j1"].get<double>() == r.squeeze[2 * k + 1]);
    CHECK(g["approach"]["open_fraction"].get<double>() == r.open_fraction[k]);
    CHECK(g["approach"]["depth_grasp_m"].get<double>() == r.depth[2 * k + 1]);
    CHECK(g["approach"]["squeeze"].get<double>() == a.approach.squeeze);
    CHECK(g["approach"]["squeeze_travel"].get<double>() == a.approach.squeeze_travel && a.approach.squeeze_travel == 0.02);
    CHECK(g["synthesis"]["contact_r"].get<double>() == 0.0);
    const auto& h = g["history"];
    CHECK(h["every"] == 10 && h["values"].size() == 3 && h["terms"][0] == "step" && h["terms"].size() == 7);
    const int64_t row = 1 + GRASPD_NUM_TERMS + 7 + 2;
    CHECK(h["joint_positions"][2][1].get<double>() == r.history[(k * 3 + 2) * row + row - 1]);
    CHECK(h["base_pose"][1][6].get<double>() == r.history[(k * 3 + 1) * row + 1 + GRASPD_NUM_TERMS + 6]);
  }
  CHECK(!exists(path + ".partial"));
  std::remove(path.c_str());
}

TEST(grasp_file_refuses_non_finite_values_by_name) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* field;
    void (*spoil)(SynthArgs&, SynthRun&, double);
  };
  const Case cases[] = {
      {"grasps[1].base_position[2]", [](SynthArgs&, SynthRun& r, double v) { r.params[r.n + 2] = v; }},
      {"grasps[0].base_quaternion_xyzw[3]", [](SynthArgs&, SynthRun& r, double v) { r.params[6] = v; }},
      {"grasps[1].joint_positions.j1", [](SynthArgs&, SynthRun& r, double v) { r.params[r.n + 8] = v; }},
      {"grasps[0].losses.grasp", [](SynthArgs&, SynthRun& r, double v) { r.terms[GRASPD_TERM_GRASP] = v; }},
      {"grasps[1].synthesis.r0", [](SynthArgs&, SynthRun& r, double v) { r.r0[1] = v; }},
      {"grasps[0].history.values[1][2]",
       [](SynthArgs&, SynthRun& r, double v) { r.history[1 * (1 + GRASPD_NUM_TERMS + 7 + 2) + 2] = v; }},
      {"object.scale", [](SynthArgs& a, SynthRun&, double v) { a.scale = v; }},
      {"synthesis.wall_s", [](SynthArgs&, SynthRun& r, double v) { r.wall_s = v; }},
  };
  const std::string path = "test_cli_bad.json";
  for (const Case& c : cases)
    for (double v : {nan, inf, -inf}) {
      SynthArgs a;
      SynthRun r;
      example(&a, &r);
      c.spoil(a, r, v);
      std::remove(path.c_str());
      const std::string err = write_grasp_file(path, a, r);
      const std::string want = std::string(c.field) + " is not finite (" + (v != v ? "nan" : v > 0 ? "inf" : "-inf") + ")";
      CHECK_MSG(err.find(want) != std::string::npos, "'" + err + "' should name " + want);
      CHECK_MSG(!exists(path) && !exists(path + ".partial"), c.field);
    }
}

TEST(grasp_file_records_constraint_status_and_the_run_counts_it) {
  SynthArgs a;
  SynthRun r;
  example(&a, &r);  // terms 0.1 + t/3 (+ 2 for grasp 1): task 0.1, 2.1; limit 1.1, 3.1; grasp 1.77, 3.77
  r.v_ref = 0.5;
  r.c_task = 0.5;  // task bound 1
  r.c_limit = 2;
  const std::string path = "test_cli_constraints.json";
  CHECK(write_grasp_file(path, a, r).empty());
  const nlohmann::json d = read_json(path);
  std::remove(path.c_str());
  for (int k = 0; k < 2; ++k) {
    const auto& c = d["grasps"][k]["constraints"];
    const double* t = r.terms.data() + GRASPD_NUM_TERMS * k;
    CHECK(c["task"]["term"] == "task" && c["task"]["value"].get<double>() == t[GRASPD_TERM_TASK]);
    CHECK(c["task"]["bound"].get<double>() == 1.0 && c["task"]["met"] == (k == 0));
    CHECK(c["limit"]["term"] == "limit" && c["limit"]["value"].get<double>() == t[GRASPD_TERM_LIMIT]);
    CHECK(c["limit"]["bound"].get<double>() == 2.0 && c["limit"]["met"] == (k == 0));
  }
  CHECK(constraint_summary(r) == "task constraint met by 1 of 2 grasps, limit constraint by 1 of 2");
  const std::string w = constraint_warning(r);
  CHECK_MSG(w.rfind("task constraint missed by 1 of 2 grasps (closest: task 2.1 against a bound of 1; ", 0) == 0, w);
  CHECK_MSG(w.find("; limit constraint missed by 1 of 2 grasps (closest: limit 3.1 against a bound of 2; ") !=
                std::string::npos,
            w);
  // Not relaxed: the task constraint bounds the grasp term (synthesize.cpp's Mdmm.task_term).
  r.relaxed = false;
  ConstraintStatus cs[kNumConstraints];
  constraint_status(r, 0, cs);
  CHECK(std::string(cs[0].term) == "grasp" && cs[0].value == r.terms[GRASPD_TERM_GRASP] && !cs[0].met);
  CHECK(constraint_summary(r) == "task constraint met by 0 of 2 grasps, limit constraint by 1 of 2");
  // Everything met: no warning.
  r.relaxed = true;
  r.c_task = r.c_limit = 100;
  CHECK(constraint_warning(r).empty());
  CHECK(constraint_summary(r) == "task constraint met by 2 of 2 grasps, limit constraint by 2 of 2");
}

TEST(grasp_file_unwritable_folder_is_an_error) {
  SynthArgs a;
  SynthRun r;
  example(&a, &r);
  const std::string err = write_grasp_file("/no/such/folder/g.json", a, r);
  CHECK(err.find("cannot write '/no/such/folder/g.json': No such file") != std::string::npos);
}

TEST_MAIN("cli")
