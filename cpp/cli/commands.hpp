// The commands graspd_cli runs itself (one file each) and the hand-over of the commands the
// Python package implements; graspd_cli.cpp's table dispatches to them. Each takes the
// arguments after its name.
#pragma once

namespace graspd_cli {

int cmd_hand(int argc, char** argv);   // cmd_hand.cpp
int cmd_sdf(int argc, char** argv);    // cmd_sdf.cpp
int cmd_synth(int argc, char** argv);  // cmd_synth.cpp

// Runs `PYTHON -m graspd._commands name args...` with the interpreter that owns this
// binary's Python package (python_command.cpp); returns only when it cannot start it.
int run_python_command(const char* name, int argc, char** argv);

}  // namespace graspd_cli
