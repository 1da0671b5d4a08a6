#pragma once
// Test helper: the message of the std::invalid_argument a call throws.

#include <stdexcept>
#include <string>

namespace hitch::testing {

/// Runs fn(); returns the what() of the std::invalid_argument it throws, or "" when it throws
/// none. Other exceptions propagate (and fail the test).
template <class Fn>
std::string invalid_argument_message(Fn&& fn) {
  try {
    fn();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

}  // namespace hitch::testing
