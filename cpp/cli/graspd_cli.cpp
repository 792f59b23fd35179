// graspd_cli: command-line front end over the C ABI only (what a C++ user links).
//
// The one table of commands (kCommands) lives here, in the binary: every install has the
// binary (a C++-only install has nothing else), so it is the front door that can list every
// command and say what a missing piece needs. `python -m graspd` and the `graspd_cli` script
// of the Python package start this binary; the commands the Python package implements (eval,
// fuse, export, plot: PyBullet, SciPy, image files, MuJoCo, matplotlib) come back to it through
// run_python_command.
#include <cstdio>
#include <cstring>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"

namespace graspd_cli {
namespace {

struct Command {
  const char* name;
  const char* help;                  // its lines under "commands:" in --help
  int (*run)(int argc, char** argv);  // nullptr: implemented by the Python package
};

const Command kCommands[] = {
    {"hand",
     "  hand URDF [--base-link L] [--geometry collision|visual] [--points N] [--seed S]\n"
     "            [--package-dir DIR]...\n"
     "      print the hand's links, joints, limits, contact-point counts and inferred hand model\n",
     cmd_hand},
    {"sdf",
     "  sdf build MESH -o OUT [--scale S] [--resolution R] [--padding P]\n"
     "      build the object's signed distance grid from a mesh file and save it\n"
     "  sdf info GRID\n"
     "      print a saved grid's size, spacing, bounds and value range\n"
     "  sdf query GRID X Y Z [--r R]\n"
     "      signed distance [m] and gradient at a point of the object frame\n",
     cmd_sdf},
    {"synth",
     "  synth --hand URDF --object MESH --out FILE [--num N] [--steps K] [--seed S] ...\n"
     "      synthesise grasps (Grasp'D) and write a grasp file; 'synth --help' lists every option\n",
     cmd_synth},
    {"fuse",
     "  fuse CAMERAS.json -o GRID [--mesh OUT.obj] [--resolution R] [--depth-scale S]\n"
     "      fuse depth images (16-bit PNG or NPY, optional masks) into an object grid and a watertight mesh\n"
     "      (runs in the Python package)\n",
     nullptr},
    {"eval",
     "  eval FILE... [--top-k K] [-o DIR] [-j N]\n"
     "      evaluate grasp files (CA, IV, epsilon, Vol, SD in PyBullet, hold test) and write\n"
     "      the results table (runs in the Python package)\n",
     nullptr},
    {"export",
     "  export FILE... --format dexgraspbench -o DIR [--mjcf HAND.xml]\n"
     "      write the grasps in DexGraspBench's layout: hand MJCF, object pieces, one .npy per\n"
     "      grasp; needs the mujoco extra (runs in the Python package)\n",
     nullptr},
    {"view",
     "  view FILE... [--port P] [--host H] [--screenshot PNG]\n"
     "      open grasp files, evaluation results or a dataset in a 3-D web viewer (viser):\n"
     "      hand, object, contact forces, optimisation playback (runs in the Python package)\n",
     nullptr},
    {"plot",
     "  plot FILE [-o OUT.png] [--animate OUT.gif|OUT.mp4] [--grasp ID]\n"
     "      plot a grasp file's optimisation history (loss terms, constraints) or an evaluation's\n"
     "      metrics (histograms); --animate: one grasp's optimisation as a GIF (MP4 with ffmpeg);\n"
     "      needs the plot extra (runs in the Python package)\n",
     nullptr},
    {"dataset",
     "  dataset run SPEC.toml -o DIR [-j N] [--retry-failed] [--quiet]\n"
     "      synthesise, judge and filter grasps of many objects and scales, resumable\n"
     "      (runs in the Python package)\n"
     "  dataset status DIR\n"
     "      units done, failed and pending of a dataset, with the failures\n"
     "  dataset summary DIR [-o REPORT_DIR] [--gallery N]\n"
     "      Markdown report: yield per object, metric plots, throughput, failures, renders\n"
     "  dataset export DIR --format dexgraspnet|npz -o OUT [--accepted-only | --all]\n"
     "      the grasps in DexGraspNet's layout (one .npy per object) or one NPZ of arrays\n",
     nullptr},
};

std::string usage() {
  std::string u =
      "graspd_cli - differentiable contact-rich grasp synthesis (Grasp'D)\n"
      "\n"
      "usage: graspd_cli <command> [options]\n"
      "\n"
      "commands:\n";
  for (const Command& c : kCommands) u += c.help;
  u +=
      "\n"
      "options:\n"
      "  -h, --help     this help\n"
      "  --version      library version\n"
      "\n"
      "Lengths are metres, angles radians, all in the object mesh's own frame.\n";
  return u;
}

}  // namespace
}  // namespace graspd_cli

int main(int argc, char** argv) {
  using namespace graspd_cli;
  if (graspd_version() != GRASPD_VERSION_NUMBER) {
    std::fprintf(stderr, "graspd_cli: library version %s does not match the header's\n", graspd_version_string());
    return 1;
  }
  if (argc < 2) {
    std::fputs(usage().c_str(), stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help" || cmd == "help") {
    std::fputs(usage().c_str(), stdout);
    return 0;
  }
  if (cmd == "--version") {
    std::printf("graspd %s\n", graspd_version_string());
    return 0;
  }
  for (const Command& c : kCommands)
    if (cmd == c.name) return c.run ? c.run(argc - 2, argv + 2) : run_python_command(c.name, argc - 2, argv + 2);
  return usage_error(nullptr, "unknown command '" + cmd + "'");
}
