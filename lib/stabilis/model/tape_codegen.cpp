#include "stabilis/model/tape_codegen.hpp"

#include "stabilis/model/error.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace stabilis::model {
namespace {

// "r<index>" (appended rather than operator+(const char*, string&&), which trips GCC 12's
// false -Wrestrict positive).
std::string RegisterName(std::size_t index) {
  std::string name = "r";
  name += std::to_string(index);
  return name;
}

// The right-hand side Tape::Evaluate computes for `ins`, over the names of its operands.
std::string Expression(const TapeInstruction& ins, const std::string& a, const std::string& b,
                       const std::string& c) {
  const std::string k0 = CppDoubleLiteral(ins.k0), k1 = CppDoubleLiteral(ins.k1);
  switch (ins.op) {
    case TapeOp::kAdd:
      return a + " + " + b;
    case TapeOp::kSub:
      return a + " - " + b;
    case TapeOp::kMul:
      return a + " * " + b;
    case TapeOp::kMulK:
      return k0 + " * " + a + " * " + b;
    case TapeOp::kSquare:
      return a + " * " + a;
    case TapeOp::kRecip:
      return "1.0 / " + a;
    case TapeOp::kAffine:
      return k0 + " * " + a + " + " + k1;
    case TapeOp::kAxpy:
      return a + " + " + k0 + " * " + b;
    case TapeOp::kLinComb:
      return k0 + " * " + a + " + " + k1 + " * " + b;
    case TapeOp::kMulAdd:
      return a + " + " + b + " * " + c;
    case TapeOp::kMulSub:
      return a + " - " + b + " * " + c;
    case TapeOp::kMulAxpy:
      return a + " + " + k0 + " * " + b + " * " + c;
    case TapeOp::kPowK:
      return "std::pow(" + a + ", " + k0 + ")";
    case TapeOp::kKPow:
      return "std::pow(" + k0 + ", " + a + ")";
    case TapeOp::kPow:
      return "std::pow(" + a + ", " + b + ")";
    case TapeOp::kSqrt:
      return "std::sqrt(" + a + ")";
    case TapeOp::kExp:
      return "std::exp(" + a + ")";
    case TapeOp::kLog:
      return "std::log(" + a + ")";
    case TapeOp::kSin:
      return "std::sin(" + a + ")";
    case TapeOp::kCos:
      return "std::cos(" + a + ")";
    case TapeOp::kTan:
      return "std::tan(" + a + ")";
    case TapeOp::kTanh:
      return "std::tanh(" + a + ")";
    case TapeOp::kAtan:
      return "std::atan(" + a + ")";
    case TapeOp::kAbs:
      return "std::fabs(" + a + ")";
  }
  throw std::logic_error("GenerateTapeFunction: unknown tape operation");
}

}  // namespace

bool IsCIdentifier(const std::string& name) {
  if (name.empty()) return false;
  if (!(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_')) return false;
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

std::string CppDoubleLiteral(double value) {
  if (std::isnan(value)) return "std::numeric_limits<double>::quiet_NaN()";
  if (std::isinf(value)) {
    return value > 0 ? "std::numeric_limits<double>::infinity()"
                     : "(-std::numeric_limits<double>::infinity())";
  }
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  std::string text = buffer;
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  if (std::signbit(value)) text = "(" + text + ")";
  return text;
}

std::string GenerateTapeFunction(const Tape& tape, const std::string& function_name,
                                 const TapeCodegenOptions& options) {
  if (!IsCIdentifier(function_name)) {
    throw PreconditionError("GenerateTapeFunction: '" + function_name +
                                "' is not a C++ identifier");
  }
  const std::size_t n = tape.num_inputs();
  const auto& code = tape.instructions();
  // name[reg]: the value register `reg` holds at the current point of the program.
  std::vector<std::string> name(tape.workspace_size());
  for (std::size_t i = 0; i < n; ++i) name[i] = RegisterName(i);
  // Which inputs and results are read, so that no unused variable is declared.
  std::vector<bool> input_read(n, false), result_read(code.size(), false);
  {
    std::vector<long> defined_by(tape.workspace_size(), -1);  // −1: still the input
    auto read = [&](std::uint32_t reg) {
      if (defined_by[reg] >= 0) {
        result_read[static_cast<std::size_t>(defined_by[reg])] = true;
      } else if (reg < n) {
        input_read[reg] = true;
      }
    };
    for (std::size_t k = 0; k < code.size(); ++k) {
      const TapeInstruction& ins = code[k];
      const int reads = TapeOpArity(ins.op);
      read(ins.a);
      if (reads >= 2) read(ins.b);
      if (reads >= 3) read(ins.c);
      defined_by[ins.d] = static_cast<long>(k);
    }
    for (const Tape::Store& s : tape.stores()) read(s.reg);
  }

  const std::string& in = options.indent;
  std::ostringstream out;
  out << (options.inline_function ? "inline " : "") << "void " << function_name
      << "(const double* in, double* out) noexcept {\n";
  out << in << "// " << n << " inputs, " << code.size() << " instructions, " << tape.num_outputs()
      << " outputs (generated from a stabilis::model::Tape)\n";
  bool any_input = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!input_read[i]) continue;
    out << in << "const double r" << i << " = in[" << i << "];\n";
    any_input = true;
  }
  if (!any_input) out << in << "static_cast<void>(in);\n";
  for (std::size_t k = 0; k < code.size(); ++k) {
    const TapeInstruction& ins = code[k];
    const int reads = TapeOpArity(ins.op);
    const std::string result = RegisterName(n + k);
    out << in << "const double " << result << " = "
        << Expression(ins, name[ins.a], reads >= 2 ? name[ins.b] : std::string(),
                      reads >= 3 ? name[ins.c] : std::string())
        << ";\n";
    if (!result_read[k]) out << in << "static_cast<void>(" << result << ");\n";
    name[ins.d] = result;
  }
  // Constants first, then registers: the order Evaluate writes them in.
  for (const Tape::ConstantStore& s : tape.constant_stores()) {
    out << in << "out[" << s.output << "] = " << CppDoubleLiteral(s.value) << ";\n";
  }
  for (const Tape::Store& s : tape.stores()) {
    out << in << "out[" << s.output << "] = " << name[s.reg] << ";\n";
  }
  if (tape.num_outputs() == 0) out << in << "static_cast<void>(out);\n";
  out << "}\n";
  return out.str();
}

}  // namespace stabilis::model
