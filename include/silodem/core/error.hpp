#pragma once
#include <stdexcept>
#include <string>

namespace silodem {

// Where a value came from in a scene file; line 0 means "not from a file".
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
};

// Bad input: reported as FILE:LINE:COL: message, exit code 2, nothing written.
class InputError : public std::runtime_error {
 public:
  InputError(const SourceLocation& where, const std::string& message)
      : std::runtime_error(format(where, message)), where_(where) {}
  const SourceLocation& where() const { return where_; }

 private:
  static std::string format(const SourceLocation& where, const std::string& message) {
    if (where.file.empty()) return message;
    if (where.line == 0) return where.file + ": " + message;
    return where.file + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) + ": " + message;
  }
  SourceLocation where_;
};

// Numerical trouble during a run (NaN, deep overlap, too fast a particle): exit code 3.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace silodem
