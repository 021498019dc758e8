// stereonav: the onboard obstacle-avoidance and navigation module. Subcommand dispatch over the
// registered commands (see command_registry.h).
#include <cstdio>
#include <cstring>
#include <exception>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "run/version.h"

namespace {

void print_usage(FILE* out) {
  std::fputs("usage: stereonav <command> [options]\ncommands:\n", out);
  int count = 0;
  const stereonav::app::Command* const* commands = stereonav::app::all_commands(&count);
  for (int i = 0; i < count; ++i) std::fprintf(out, "  %-10s %s\n", commands[i]->name, commands[i]->summary);
  std::fputs("Run 'stereonav <command> --help' (or -h) for a command's options; 'stereonav --version' for the build.\n", out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && (std::strcmp(argv[1], "--version") == 0 || std::strcmp(argv[1], "-V") == 0)) {
    std::printf("stereonav %s (git %s)\n", stereonav::app::version(), stereonav::app::git_describe());
    return 0;
  }
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    print_usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const stereonav::app::Command* command = stereonav::app::find_command(argv[1]);
  if (command == nullptr) {
    std::fprintf(stderr, "stereonav: unknown command '%s'\n", argv[1]);
    print_usage(stderr);
    return 2;
  }
  try {
    return command->run(argc, argv);
  } catch (const stereonav::app::UsageError& e) {
    std::fprintf(stderr, "stereonav %s: %s\nRun 'stereonav %s --help' for its options.\n", argv[1], e.what(),
                 argv[1]);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stereonav %s: %s\n", argv[1], e.what());
    return 1;
  }
}
