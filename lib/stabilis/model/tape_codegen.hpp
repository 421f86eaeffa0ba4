// A Tape (tape.hpp) printed as straight-line C++: the "exported as generated code" form of the
// compiled model functions, for the embedded runtime (lib/stabilis/runtime).
//
// The generated function is
//
//   inline void NAME(const double* in, double* out) noexcept {
//     const double r0 = in[0];            // inputs, those the program reads
//     ...
//     const double r7 = r3 + -2.0 * r5 * r6;  // one line per instruction, in the tape's order
//     ...
//     out[0] = r7;  out[1] = 0.5;         // outputs: registers or folded constants
//   }
//
// Bit identity with Tape::Evaluate (what the tests check): every instruction becomes exactly
// the C++ expression Evaluate computes for it, with the same association (k0 · a · b is
// (k0 · a) · b) and the same functions (std::sqrt, std::pow, std::exp, ..., std::fabs), and
// every immediate is printed with 17 significant digits ("%.17g"), which round-trips a double.
// Registers are reused by the tape; here each instruction gets its own name (r<n + k> for
// instruction k, r<i> for input i), so the value a later instruction reads is the one the
// tape's register held at that point. Compilers must not contract a·b + c into an FMA for the
// results to stay bit-identical: GCC/Clang in ISO mode (-std=c++17, no GNU extensions) on
// x86-64 do not; elsewhere compile the generated code with -ffp-contract=off.
//
// The code needs only <cmath> (and <limits> when a constant is ±Inf or NaN); it allocates
// nothing, throws nothing, and reads no global state, so it compiles in a -fno-exceptions
// -fno-rtti C++17 translation unit. Cost: the tape's num_instructions() operations, without
// the dispatch of Evaluate.
#pragma once

#include <string>

#include "stabilis/model/tape.hpp"

namespace stabilis::model {

struct TapeCodegenOptions {
  // Indentation of the function body (the signature is not indented).
  std::string indent = "  ";
  // Emit `inline` (for headers included by several translation units).
  bool inline_function = true;
};

// [A-Za-z_][A-Za-z0-9_]*: a name that can stand as a C or C++ identifier in generated code (the
// spec's name and its symbols, the generated functions).
bool IsCIdentifier(const std::string& name);

// A double as a C++ literal that reads back as the same double: "%.17g" with ".0" appended to
// integers, negative values in parentheses; ±Inf and NaN as std::numeric_limits expressions.
std::string CppDoubleLiteral(double value);

// The tape as a C++ function `void function_name(const double* in, double* out) noexcept`
// (in: num_inputs() doubles, out: num_outputs() doubles; they may alias, inputs are read
// first). @throws PreconditionError if function_name is not a C++ identifier.
std::string GenerateTapeFunction(const Tape& tape, const std::string& function_name,
                                 const TapeCodegenOptions& options = {});

}  // namespace stabilis::model
