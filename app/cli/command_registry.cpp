// Fixed table of registered subcommands (filled before main runs).
#include "cli/command_registry.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace stereonav::app {
namespace {

constexpr int kMaxCommands = 64;

struct Table {
  const Command* sorted[kMaxCommands];
  Command storage[kMaxCommands];
  int count = 0;
};

// Function-local static: registration runs during other files' static initialisation.
Table& table() {
  static Table t;
  return t;
}

}  // namespace

bool register_command(const Command& command) {
  Table& t = table();
  if (t.count == kMaxCommands || find_command(command.name) != nullptr) {
    std::fprintf(stderr, "stereonav: cannot register command '%s' (duplicate or table full)\n", command.name);
    std::abort();
  }
  t.storage[t.count] = command;
  t.sorted[t.count] = &t.storage[t.count];
  ++t.count;
  std::sort(t.sorted, t.sorted + t.count,
            [](const Command* a, const Command* b) { return std::strcmp(a->name, b->name) < 0; });
  return true;
}

const Command* find_command(const char* name) {
  const Table& t = table();
  for (int i = 0; i < t.count; ++i) {
    if (std::strcmp(t.storage[i].name, name) == 0) return &t.storage[i];
  }
  return nullptr;
}

const Command* const* all_commands(int* count) {
  *count = table().count;
  return table().sorted;
}

}  // namespace stereonav::app
