// The one validation shape of algo/: every stage config has a free `ConfigError validate(const
// XConfig&)` naming its first invalid field, checked at init where the caller can report it (the
// stages also refuse an invalid config at run time, with kInvalidArgument).
#pragma once

namespace stereonav {

// The first invalid field ("leaf_m"), and for a composed config (CoreConfig, NavigatorConfig) the
// section holding it ("voxel"); no field (false) when the config is usable.
struct [[nodiscard]] ConfigError {
  const char* section = nullptr;
  const char* field = nullptr;

  constexpr ConfigError() = default;
  // Implicit, so that a stage's validate() reads `return "leaf_m";` / `return nullptr;`.
  constexpr ConfigError(const char* field_name) : field(field_name) {}  // NOLINT(google-explicit-constructor)
  constexpr ConfigError(const char* section_name, const char* field_name) : section(section_name), field(field_name) {}
  explicit operator bool() const { return field != nullptr; }
};

// `inner` (from a sub-config's validate) placed under `section`, unless it names one already.
constexpr ConfigError in_section(const char* section, const ConfigError& inner) {
  return inner.section != nullptr ? inner : ConfigError{section, inner.field};
}

}  // namespace stereonav
