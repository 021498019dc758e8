// Scenario files (docs/simulator.md): YAML -> sim::Scenario, validated strictly (unknown keys,
// types, ranges, walls not axis-aligned, a start inside a box...). Init time: allocates, throws
// ConfigFileError naming the key.
#pragma once

#include <string>

#include "stereonav/sim/scenario.h"

namespace stereonav::app {

// `name_or_path`: a bundled scenario's name (`default`, `corridor`, ...) or a YAML file.
sim::Scenario load_scenario(const std::string& name_or_path);
std::string scenario_text(const std::string& name_or_path);  // what load_scenario parses
sim::Scenario parse_scenario(const std::string& text, const std::string& source);

}  // namespace stereonav::app
