// The table of `stereonav` subcommands. Each command's file registers itself with
// STEREONAV_COMMAND, so adding a command touches no shared file.
#pragma once

namespace stereonav::app {

using CommandFn = int (*)(int argc, char** argv);  // returns the process exit code

struct Command {
  const char* name;     // as typed: `stereonav <name>`
  const char* summary;  // one line for `stereonav --help`
  CommandFn run;
};

// Registers at static-initialisation time; returns true so it can initialise a namespace-scope bool.
bool register_command(const Command& command);
// nullptr when no command has that name.
const Command* find_command(const char* name);
// Every registered command, sorted by name; `count` receives how many.
const Command* const* all_commands(int* count);

}  // namespace stereonav::app

#define STEREONAV_COMMAND_CONCAT2(a, b) a##b
#define STEREONAV_COMMAND_CONCAT(a, b) STEREONAV_COMMAND_CONCAT2(a, b)
// STEREONAV_COMMAND("grab", "summary", cmd_grab);  at namespace scope in the command's .cpp.
#define STEREONAV_COMMAND(name, summary, fn)                                                  \
  namespace {                                                                                 \
  const bool STEREONAV_COMMAND_CONCAT(registered_command_, __LINE__) =                        \
      ::stereonav::app::register_command(::stereonav::app::Command{name, summary, fn});       \
  }
