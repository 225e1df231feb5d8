#pragma once
// Troupe's one error type: every failure a user can cause (bad file, bad option, bad data)
// is thrown as troupe::Error with a message that names the input and the problem. The CLI
// prints it as one line and exits non-zero.
#include <stdexcept>
#include <string>

namespace troupe {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// "path: problem", the shape of every file-related message.
[[noreturn]] inline void fail_file(const std::string& path, const std::string& problem) {
  throw Error(path + ": " + problem);
}

}  // namespace troupe
