// graspd_cli sdf build | info | query: the object's signed distance grid.
#include <chrono>
#include <cstdio>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"

namespace graspd_cli {

namespace {
void print_info(const graspd_sdf_info& s) {
  std::printf("grid %lld x %lld x %lld nodes, spacing %.6g m\n", (long long)s.dims[0], (long long)s.dims[1],
              (long long)s.dims[2], s.spacing);
  std::printf("origin      (%.6g, %.6g, %.6g) m\n", s.origin[0], s.origin[1], s.origin[2]);
  std::printf("mesh bounds (%.6g, %.6g, %.6g) .. (%.6g, %.6g, %.6g) m\n", s.bbox_min[0], s.bbox_min[1], s.bbox_min[2],
              s.bbox_max[0], s.bbox_max[1], s.bbox_max[2]);
  std::printf("values      [%.6g, %.6g] m\n", s.min_value, s.max_value);
  if (s.num_faces) std::printf("source mesh %lld vertices, %lld faces\n", (long long)s.num_vertices, (long long)s.num_faces);
  std::printf("open-surface rays %.3f%%%s\n", 100 * s.unreliable_line_fraction,
              s.unreliable_line_fraction > 0 ? " (mesh has holes; signs from the remaining rays)" : "");
}

int sdf_build(int argc, char** argv) {
  if (argc < 1) return usage_error(nullptr, "sdf build: missing mesh path");
  const std::string mesh = argv[0];
  std::string out;
  double scale = 1.0, padding = 0.01;
  long long res = 256;
  ArgCursor args(argc - 1, argv + 1);
  while (!args.done()) {
    const std::string a = args.next();
    const char* v = args.value();
    if (!v) return usage_error(nullptr, "sdf build: option '" + a + "' needs a value");
    if (a == "-o" || a == "--output") out = v;
    else if (a == "--scale") { if (!parse_double(v, &scale)) return usage_error(nullptr, "--scale needs a number"); }
    else if (a == "--padding") { if (!parse_double(v, &padding)) return usage_error(nullptr, "--padding needs a number"); }
    else if (a == "--resolution") { if (!parse_int(v, &res)) return usage_error(nullptr, "--resolution needs an integer"); }
    else return usage_error(nullptr, "sdf build: unknown option '" + a + "'");
  }
  if (out.empty()) return usage_error(nullptr, "sdf build: give the output file with -o");
  graspd_sdf* raw = nullptr;
  const auto t0 = std::chrono::steady_clock::now();
  if (graspd_sdf_create_from_file(mesh.c_str(), scale, res, padding, &raw) != GRASPD_OK)
    return fail(nullptr, "cannot build grid");
  const SdfPtr sdf(raw);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (graspd_sdf_save(sdf.get(), out.c_str()) != GRASPD_OK) return fail(nullptr, "cannot save grid");
  graspd_sdf_info info;
  graspd_sdf_get_info(sdf.get(), &info);
  std::printf("built in %.2f s with %d threads, saved to %s\n", secs, graspd_get_num_threads(), out.c_str());
  print_info(info);
  return 0;
}

int sdf_info_or_query(const std::string& sub, int argc, char** argv) {
  if (argc < 1) return usage_error(nullptr, "sdf " + sub + ": missing grid path");
  graspd_sdf* raw = nullptr;
  if (graspd_sdf_load(argv[0], &raw) != GRASPD_OK) return fail(nullptr, "cannot load grid");
  const SdfPtr sdf(raw);
  if (sub == "info") {
    graspd_sdf_info info;
    graspd_sdf_get_info(sdf.get(), &info);
    print_info(info);
    return 0;
  }
  double p[3], r = 0;
  if (argc < 4 || !parse_double(argv[1], &p[0]) || !parse_double(argv[2], &p[1]) || !parse_double(argv[3], &p[2]))
    return usage_error(nullptr, "sdf query: needs X Y Z numbers");
  if (argc == 6 && std::string(argv[4]) == "--r") {
    if (!parse_double(argv[5], &r)) return usage_error(nullptr, "--r needs a number");
  } else if (argc != 4) {
    return usage_error(nullptr, "sdf query: unexpected arguments");
  }
  double phi, grad[3];
  if (graspd_sdf_query(sdf.get(), p, 1, r, &phi, grad) != GRASPD_OK) return fail(nullptr, "query failed");
  std::printf("phi %.9g m  grad (%.6f, %.6f, %.6f)\n", phi, grad[0], grad[1], grad[2]);
  return 0;
}
}  // namespace

int cmd_sdf(int argc, char** argv) {
  if (argc < 1) return usage_error(nullptr, "sdf: missing subcommand (build, info, query)");
  const std::string sub = argv[0];
  if (sub == "build") return sdf_build(argc - 1, argv + 1);
  if (sub == "info" || sub == "query") return sdf_info_or_query(sub, argc - 1, argv + 1);
  return usage_error(nullptr, "sdf: unknown subcommand '" + sub + "'");
}

}  // namespace graspd_cli
