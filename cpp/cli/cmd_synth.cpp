// graspd_cli synth: parse the options, synthesise, write the grasp file.
#include <cstdio>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "synth.hpp"

namespace graspd_cli {

int cmd_synth(int argc, char** argv) {
  SynthArgs args;
  bool help = false;
  if (const int rc = parse_synth_args(argc, argv, &args, &help)) return rc;
  if (help) {
    std::fputs(synth_usage().c_str(), stdout);
    return 0;
  }
  SynthRun run;
  if (const int rc = run_synthesis(args, &run)) return rc;
  const std::string err = write_grasp_file(args.out, args, run);
  if (!err.empty()) {
    std::fprintf(stderr, "graspd_cli synth: %s\n", err.c_str());
    return 1;
  }
  const std::string warning = constraint_warning(run);
  if (!warning.empty()) std::fprintf(stderr, "graspd_cli synth: warning: %s\n", warning.c_str());
  std::fprintf(stderr, "wrote %lld grasps to %s (%.1f s, %.3f s per grasp)\n%s\n", args.num, args.out.c_str(),
               run.wall_s, run.wall_s / double(args.num), constraint_summary(run).c_str());
  return 0;
}

}  // namespace graspd_cli
