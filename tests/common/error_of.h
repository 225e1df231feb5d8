#pragma once
// The message of the troupe::Error that f throws, or "" when it throws none: for tests that
// check an error names the input and the problem.
#include <functional>
#include <string>

#include "core/error.h"

namespace troupe::testing {

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace troupe::testing
