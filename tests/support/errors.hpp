#pragma once
/// @file The message of the InputError a call throws, for tests that check what a user reads.
#include <functional>
#include <string>

#include "awquad/math/error.hpp"

namespace awquad::test {

/// What f throws as InputError, or `none` when it throws nothing (another exception escapes).
inline std::string input_error_of(const std::function<void()>& f, const std::string& none) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return none;
}

}  // namespace awquad::test
