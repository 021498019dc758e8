// The `stereonav` subcommands. Each returns the process exit code.
#pragma once

namespace stereonav::app {

int cmd_process(int argc, char** argv);  // stereonav process --pcd FILE ...
int cmd_synth(int argc, char** argv);    // stereonav synth --out FILE.pcd ...

}  // namespace stereonav::app
