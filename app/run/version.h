// This build's version (CMake's project version) and its source's `git describe` ("unknown" when
// built outside a git checkout): `stereonav --version`, the start log line, summary.json.
#pragma once

namespace stereonav::app {

const char* version();       // "0.1.0"
const char* git_describe();  // "116fc3e-dirty", "v0.1.0-3-g116fc3e"

}  // namespace stereonav::app
