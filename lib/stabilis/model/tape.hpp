// Compiled numeric evaluation of symbolic expressions: a register-machine tape.
//
// A Tape is compiled once from a list of GiNaC expressions y_j = g_j(x_1, ..., x_n) (the
// outputs) over an ordered list of GiNaC symbols x_i (the inputs), and then evaluates all
// outputs at a numeric point without touching GiNaC, without allocating and without
// locking. It is what the simulator, the trim solver and the optimizers call in their inner
// loops for f(x,u) and its Jacobians ∂f/∂x, ∂f/∂u (Rubio 2018 eq. (52) for the manipulator);
// GiNaC `evalf` is never called per evaluation.
//
// Compilation (cost linear in the size of the expression DAG, times log for the maps):
//   * constants are folded to double: every symbol-free sub-expression (numbers, Pi, sin(2),
//     sqrt(2)) is evaluated once at compile time with the same double functions the tape
//     uses, and numeric factors of products / terms of sums become immediates of the
//     instruction that consumes them;
//   * common sub-expressions are shared: sub-expressions are hash-consed on GiNaC's
//     structural order (`ex_is_less`), across all outputs, so a sub-expression that occurs
//     many times (the denominator D of the manipulator, sums such as x+y) is computed once;
//     integer powers of one base share their intermediate results;
//   * integer powers become multiplication chains by binary powering (x^2 = x·x,
//     x^3 = x^2·x, x^5 = (x^2)^2·x: ⌊log2 n⌋ + popcount(n) − 1 multiplications), negative
//     powers one reciprocal of the base followed by a chain (x^-1 = 1/x, x^-2 = (1/x)^2),
//     half-integer powers a square root followed by a chain (x^(3/2) = sqrt(x)^3); any other
//     power calls std::pow;
//   * sums and products are fused into the instructions below (k·a + c, a + k·b,
//     a + k·b·c, k·a·b), so a term c·x·y of a sum costs one instruction;
//   * dead values are never emitted and registers are reused after their last use, so the
//     workspace holds only the values that are live at the same time;
//   * the program does not depend on GiNaC's internal term order (which follows hash values
//     that change with symbol creation order and from process to process): operands of sums
//     and products are visited in the order of a key built from names and values, so the
//     same model gives the same tape and bit-identical results in every run.
//
// Instruction set (w is the workspace, d the destination, a, b, c operand registers, k0, k1
// immediates; every instruction is one `switch` case on one double array):
//   Add      w[d] = w[a] + w[b]          Sub      w[d] = w[a] − w[b]
//   Mul      w[d] = w[a] · w[b]          MulK     w[d] = k0 · w[a] · w[b]
//   Square   w[d] = w[a] · w[a]          Recip    w[d] = 1 / w[a]
//   Affine   w[d] = k0 · w[a] + k1       Axpy     w[d] = w[a] + k0 · w[b]
//   LinComb  w[d] = k0 · w[a] + k1 · w[b]
//   MulAdd   w[d] = w[a] + w[b] · w[c]   MulSub   w[d] = w[a] − w[b] · w[c]
//   MulAxpy  w[d] = w[a] + k0 · w[b] · w[c]
//   PowK     w[d] = pow(w[a], k0)        KPow     w[d] = pow(k0, w[a])
//   Pow      w[d] = pow(w[a], w[b])
//   Sqrt Exp Log Sin Cos Tan Tanh Atan Abs   w[d] = fn(w[a])   (the std:: functions)
// An evaluation copies the n inputs into w[0..n), runs the instructions in order, and then
// writes each output from its register (or its folded constant; when at least a quarter of
// the outputs are constants, as in sparse Jacobians, all constants are block-copied first).
// Its cost is one pass over num_instructions() instructions of 40 bytes each, plus
// num_inputs() + num_outputs() copies. Measured on the manipulator (f, ∂f/∂x, ∂f/∂u: 60
// outputs, 22 instructions): about 2.6 times a hand-written C++ function of the same model,
// and several hundred times faster than GiNaC subs + evalf (tools/bench/bench_tape.cpp).
//
// Floating-point semantics are IEEE 754 without any checks: a division by zero gives ±inf
// (or NaN for 0/0 and 0·inf), log of a negative number NaN, and these propagate to the
// outputs. The caller checks finiteness where it matters (std::isfinite on the outputs); the
// tape never throws while evaluating. Results may differ from an exact evaluation by a few
// ulps per operation, since sums and products are evaluated in the tape's own order.
//
// Supported expressions: numbers (real), symbols among the inputs, GiNaC constants (Pi,
// Euler, Catalan), sums, products, powers, and the functions sqrt, exp, log, sin, cos, tan,
// tanh, atan, abs. Anything else (other functions, derivatives of abstract functions,
// relations, matrices, lists, complex numbers, symbols that are not inputs) is rejected by
// Compile with PreconditionError, e.g. "Tape::Compile: unsupported function 'asin'".
// Expressions are a programmer's input (the spec parser produces them), not a user's, so
// the error is PreconditionError (a std::invalid_argument) rather than stabilis::InputError.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <ginac/ginac.h>

namespace stabilis::model {

// Compilation switches, mainly to measure what each optimization buys.
struct TapeOptions {
  // Share equal sub-expressions (hash-consing). Off: every occurrence is compiled anew,
  // which is the "naive" tape the tests and the benchmark compare against.
  bool share_subexpressions = true;
  // Fuse coefficients and two-factor products into the instructions that consume them
  // (Affine, Axpy, MulAdd, MulAxpy, MulK). Off: only Add, Mul, Affine(scale) and the like.
  bool fuse = true;
};

// One operation of the tape; see the instruction set in the file comment.
enum class TapeOp : std::uint8_t {
  kAdd,
  kSub,
  kMul,
  kMulK,
  kSquare,
  kRecip,
  kAffine,
  kAxpy,
  kLinComb,
  kMulAdd,
  kMulSub,
  kMulAxpy,
  kPowK,
  kKPow,
  kPow,
  kSqrt,
  kExp,
  kLog,
  kSin,
  kCos,
  kTan,
  kTanh,
  kAtan,
  kAbs,
};

// Mnemonic of an operation ("Add", "MulAxpy", ...), for listings.
const char* TapeOpToString(TapeOp op);

// Number of register operands `op` reads: a, then b, then c (1 to 3).
int TapeOpArity(TapeOp op);

struct TapeInstruction {
  TapeOp op = TapeOp::kAdd;
  std::uint32_t d = 0;  // destination register
  std::uint32_t a = 0;  // operand registers (unused ones are 0)
  std::uint32_t b = 0;
  std::uint32_t c = 0;
  double k0 = 0.0;  // immediates (unused ones are 0)
  double k1 = 0.0;
};

class Tape {
 public:
  // An empty tape: no inputs, no outputs.
  Tape() = default;

  // Compiles outputs[j] as functions of inputs[0..n). The order of `inputs` is the order of
  // the `inputs` array passed to Evaluate, the order of `outputs` that of `outputs`.
  // @throws PreconditionError if an input symbol is listed twice, an output contains a
  //         symbol that is not an input, or an unsupported construct (see file comment).
  static Tape Compile(const std::vector<GiNaC::ex>& outputs,
                      const std::vector<GiNaC::symbol>& inputs);
  static Tape Compile(const std::vector<GiNaC::ex>& outputs,
                      const std::vector<GiNaC::symbol>& inputs, const TapeOptions& options);

  // outputs[0..num_outputs()) = g(inputs[0..num_inputs())), using workspace[0..workspace_size())
  // as scratch. Allocates nothing, never throws; thread-safe as long as each thread passes its
  // own workspace (and its own outputs). Neither inputs nor outputs may overlap the
  // workspace; inputs may alias outputs (inputs are copied into the workspace first).
  // @pre inputs has num_inputs() doubles, outputs num_outputs(), workspace workspace_size()
  //      (pointers may be null where the count is 0).
  void Evaluate(const double* inputs, double* outputs, double* workspace) const;

  // Same, with a workspace owned by the tape (allocated at compile time). Allocates nothing,
  // but is not thread-safe: one tape object per thread, or use the overload above.
  void Evaluate(const double* inputs, double* outputs);

  std::size_t num_inputs() const { return num_inputs_; }
  std::size_t num_outputs() const { return num_outputs_; }
  std::size_t num_instructions() const { return code_.size(); }
  // Doubles of scratch that Evaluate(inputs, outputs, workspace) needs (≥ num_inputs()).
  std::size_t workspace_size() const { return workspace_size_; }
  const std::vector<TapeInstruction>& instructions() const { return code_; }

  // Where each output comes from after the instructions ran: a register (OutputStore) or a
  // folded constant (ConstantStore); together they cover every output once. For code
  // generators (tape_codegen.hpp) that must reproduce Evaluate exactly.
  struct Store {
    std::uint32_t output;
    std::uint32_t reg;
  };
  struct ConstantStore {
    std::uint32_t output;
    double value;
  };
  const std::vector<Store>& stores() const { return stores_; }
  const std::vector<ConstantStore>& constant_stores() const { return constant_stores_; }

  // Human-readable program, one instruction per line ("r7 = MulAxpy r3 + (-2) * r5 * r6"),
  // then the output assignments. For debugging and documentation.
  std::string Listing() const;

 private:
  friend class TapeCompiler;

  std::size_t num_inputs_ = 0;
  std::size_t num_outputs_ = 0;
  std::size_t workspace_size_ = 0;
  std::vector<TapeInstruction> code_;
  std::vector<Store> stores_;                   // outputs computed in registers
  std::vector<ConstantStore> constant_stores_;  // outputs that folded to constants
  std::vector<double> output_template_;  // all outputs' constants, when copied as one block
  std::vector<double> own_workspace_;           // for the convenience overload
};

}  // namespace stabilis::model
