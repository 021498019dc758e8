// The message of the exception of type E a call throws, or "" when it returns: for tests that
// check what a refusal says (the key it names), not only that it threw.
#pragma once

#include <string>

namespace stereonav::test {

template <typename E, typename F>
std::string thrown_message(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

}  // namespace stereonav::test
