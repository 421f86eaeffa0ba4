// The library's two error types.
//
// Bad user input (a spec, a matrix file, a design.json) throws InputError; its what() is the
// compiler-style line "FILE:LINE:COL: error: MESSAGE" that the CLI prints before exiting with
// code 2. Lines and columns are 1-based; 0 means "unknown" and is left out of the text.
// A caller that breaks a function's documented precondition (matrices of the wrong size,
// non-finite numbers, invalid options) gets a PreconditionError: a programming error of the
// caller, not a mistake in a user's file, named "Function: what is wrong". It derives from
// std::invalid_argument, so code that catches that keeps working.
// Numerical trouble is neither: it is a status in the result the caller must read.
#pragma once

#include <stdexcept>
#include <string>

namespace stabilis {

struct SourcePosition {
  std::string file;  // as the user named it
  int line = 0;      // 1-based, 0 = unknown
  int column = 0;    // 1-based, 0 = unknown
};

class InputError : public std::runtime_error {
 public:
  InputError(SourcePosition where, const std::string& message)
      : std::runtime_error(Format(where, message)), where_(std::move(where)), message_(message) {}

  const SourcePosition& where() const { return where_; }
  // The message without the position prefix.
  const std::string& message() const { return message_; }

  static std::string Format(const SourcePosition& where, const std::string& message) {
    // Built with append(): GCC 12 warns falsely (-Wrestrict) on chains of operator+.
    std::string text;
    text.append(where.file.empty() ? std::string("<input>") : where.file);
    if (where.line > 0) {
      text.append(":").append(std::to_string(where.line));
      if (where.column > 0) text.append(":").append(std::to_string(where.column));
    }
    text.append(": error: ").append(message);
    return text;
  }

 private:
  SourcePosition where_;
  std::string message_;
};

class PreconditionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace stabilis
