// Rigorous enclosures of symbolic expressions over boxes (Boost.Interval), and the same compiled
// program in plain double for fast point evaluation.
//
// An ExpressionProgram is a straight-line program compiled once from GiNaC expressions (common
// subexpressions shared through GiNaC's structural hashing). Evaluated over a box
// X = [x_1] × … × [x_n] in interval arithmetic it returns, for every output f_k, an interval
// [f_k](X) with  f_k(x) ∈ [f_k](X) for every x ∈ X  (the inclusion property of interval
// arithmetic, Moore 1966; Neumaier, "Interval Methods for Systems of Equations", 1990, ch. 1).
// This is the basis of the region proof in region.hpp: enclosures of every second partial
// ∂²f_i/∂z_a∂z_b over the box around the ellipsoid Ω_c.
//
// Rounding. The enclosures do not switch the FPU rounding mode (that needs -frounding-math to be
// safe under optimisation). Instead OutwardRounding computes every operation in the default
// round-to-nearest mode and moves the result one ulp outward (as std::nextafter): IEEE 754 +, −, ×,
// ÷ and sqrt are correctly rounded (error ≤ ½ ulp), so one ulp outward encloses the exact
// value. exp, log, sin, cos, tan, tanh, … come from glibc, whose documented error on x86-64 is at
// most 2 ulp for these functions; they are moved 3 ulp outward.
//
// Domains. A function whose argument interval leaves its domain (log of an interval reaching 0,
// sqrt or an even root of an interval reaching below 0, division by an interval containing 0)
// yields the whole real line (or an unbounded half line), never a silently clipped interval, so a
// proof built on it fails honestly. Use IsBounded() to test a result.
//
// Supported: numbers (integers exact, other rationals and floats enclosed), symbols, the
// constants Pi and Euler, +, ·, integer powers, rational powers p/q, real powers of positive
// bases, general powers b^e = exp(e·log b), sin, cos, tan, exp, log, sqrt, tanh, sinh, cosh,
// atan, abs. Anything else throws InputError naming the function.
#pragma once

#include <ginac/ginac.h>

#include <bit>
#include <boost/numeric/interval.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace stabilis::certify {

// Boost.Interval rounding policy: round to nearest, then one (arithmetic) or three
// (transcendental) ulps outward. Stateless; safe with any compiler flags.
struct OutwardRounding {
  using unprotected_rounding = OutwardRounding;

  // std::nextafter(v, +∞), the same value for every double (NaN and +∞ stay, −∞ gives −DBL_MAX,
  // ±0 the least subnormal) but inline: glibc's out-of-line call, which also maintains errno,
  // took a quarter of a robust gain pick's time.
  static double NextUp(double v) {
    if (!(v < std::numeric_limits<double>::infinity())) return v;
    if (v == 0.0) return std::numeric_limits<double>::denorm_min();
    const auto bits = std::bit_cast<std::uint64_t>(v);
    return std::bit_cast<double>(v > 0.0 ? bits + 1 : bits - 1);  // the magnitude up or down one ulp
  }
  static double NextDown(double v) { return -NextUp(-v); }
  static double Down(double v, int ulps = 1) {
    for (int k = 0; k < ulps; ++k) v = NextDown(v);
    return v;
  }
  static double Up(double v, int ulps = 1) {
    for (int k = 0; k < ulps; ++k) v = NextUp(v);
    return v;
  }

  void init() {}
  template <class U>
  double conv_down(const U& v) {
    if constexpr (std::is_same_v<U, double> || std::is_same_v<U, float>) return v;
    else return Down(static_cast<double>(v));
  }
  template <class U>
  double conv_up(const U& v) {
    if constexpr (std::is_same_v<U, double> || std::is_same_v<U, float>) return v;
    else return Up(static_cast<double>(v));
  }
  double add_down(double x, double y) { return Down(x + y); }
  double add_up(double x, double y) { return Up(x + y); }
  double sub_down(double x, double y) { return Down(x - y); }
  double sub_up(double x, double y) { return Up(x - y); }
  double mul_down(double x, double y) { return Down(x * y); }
  double mul_up(double x, double y) { return Up(x * y); }
  double div_down(double x, double y) { return Down(x / y); }
  double div_up(double x, double y) { return Up(x / y); }
  double median(double x, double y) { return 0.5 * x + 0.5 * y; }
  double sqrt_down(double x) { return Down(std::sqrt(x)); }
  double sqrt_up(double x) { return Up(std::sqrt(x)); }
  double int_down(double x) { return std::floor(x); }
  double int_up(double x) { return std::ceil(x); }

#define STABILIS_OUTWARD_TRANSC(f)                                \
  double f##_down(double x) { return Down(std::f(x), kTranscUlps); } \
  double f##_up(double x) { return Up(std::f(x), kTranscUlps); }
  STABILIS_OUTWARD_TRANSC(exp)
  STABILIS_OUTWARD_TRANSC(log)
  STABILIS_OUTWARD_TRANSC(sin)
  STABILIS_OUTWARD_TRANSC(cos)
  STABILIS_OUTWARD_TRANSC(tan)
  STABILIS_OUTWARD_TRANSC(asin)
  STABILIS_OUTWARD_TRANSC(acos)
  STABILIS_OUTWARD_TRANSC(atan)
  STABILIS_OUTWARD_TRANSC(sinh)
  STABILIS_OUTWARD_TRANSC(cosh)
  STABILIS_OUTWARD_TRANSC(tanh)
  STABILIS_OUTWARD_TRANSC(asinh)
  STABILIS_OUTWARD_TRANSC(acosh)
  STABILIS_OUTWARD_TRANSC(atanh)
#undef STABILIS_OUTWARD_TRANSC

  static constexpr int kTranscUlps = 3;
};

using Interval = boost::numeric::interval<
    double, boost::numeric::interval_lib::policies<
                OutwardRounding, boost::numeric::interval_lib::checking_base<double>>>;

// True when both ends are finite numbers (not empty, not NaN, not unbounded).
bool IsBounded(const Interval& x);
// max(|lower|, |upper|): a bound on |v| for every v in x (+inf if x is unbounded or empty).
double Magnitude(const Interval& x);
// The point interval [v, v].
inline Interval PointInterval(double v) { return Interval(v, v); }

// A straight-line program for outputs f_k(inputs), evaluable in double and in Interval.
// Cost of one evaluation: one pass over the nodes (shared subexpressions counted once).
class ExpressionProgram {
 public:
  ExpressionProgram() = default;

  // Compiles `outputs` as functions of `inputs`. @throws InputError if an output contains a
  // symbol that is not an input, or an unsupported function (the message names it).
  static ExpressionProgram Compile(const std::vector<GiNaC::ex>& outputs,
                                   const std::vector<GiNaC::symbol>& inputs);

  int num_inputs() const { return num_inputs_; }
  int num_outputs() const { return static_cast<int>(outputs_.size()); }
  int num_nodes() const { return static_cast<int>(nodes_.size()); }

  // Point evaluation. @pre in.size() == num_inputs(), out.size() == num_outputs().
  void Evaluate(std::span<const double> in, std::span<double> out) const;
  // Enclosure over the box `in`. @pre sizes as above.
  void Evaluate(std::span<const Interval> in, std::span<Interval> out) const;

 private:
  enum class Op {
    kInput, kConst, kAdd, kMul, kPowInt, kPowRational, kPowReal, kPowGeneral,
    kSin, kCos, kTan, kExp, kLog, kTanh, kSinh, kCosh, kAtan, kAbs
  };
  struct Node {
    Op op = Op::kConst;
    int first = 0;   // first operand index in operands_
    int count = 0;   // number of operands
    int index = 0;   // input index (kInput), integer exponent (kPowInt), numerator (kPowRational)
    int denom = 1;   // denominator of a rational exponent
    double value = 0.0;          // constant (kConst) or real exponent (kPowReal)
    Interval enclosure{0.0, 0.0};  // constant enclosure (kConst)
  };
  friend class ExpressionCompiler;

  template <class T>
  void Run(std::span<const T> in, std::vector<T>& work) const;

  int num_inputs_ = 0;
  std::vector<Node> nodes_;
  std::vector<int> operands_;
  std::vector<int> outputs_;
};

// One-shot enclosure of `e` over the box (x_k ∈ box[k]). @throws InputError as Compile.
Interval EncloseOverBox(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& x,
                        const std::vector<Interval>& box);

}  // namespace stabilis::certify
