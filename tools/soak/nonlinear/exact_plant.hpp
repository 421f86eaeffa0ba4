// Exact and high-precision arithmetic for the soak's falseness tests, with GiNaC only (no code of
// the verifier, lib/stabilis/certify/verify*): doubles as the dyadic rationals they are, decimals
// as the rationals they denote, and the parsed spec's f evaluated at exact points — rational
// where the data are, otherwise by evalf at kDigits digits, so that a comparison with a relative
// gap far above 10^(−kDigits) decides it (Compare below). For a spec with parameter ranges (the
// robust twin) the plant is also evaluated at any exact p of the box: ParameterBox reads the
// box from the parsed spec's exact bounds, PrecisePlant(spec, p) substitutes p for the nominal
// values and lets the derived parameters follow.
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::soak {

using GiNaC::numeric;
using ExactVector = std::vector<numeric>;
using ExactMatrix = std::vector<ExactVector>;

inline constexpr int kDigits = 50;

// The exact value of a finite double (mantissa · 2^exponent).
numeric Exact(double x);
ExactVector Exact(const Eigen::VectorXd& x);
ExactMatrix Exact(const Eigen::MatrixXd& M);
// The rational a decimal such as "-1.25e-3" denotes.
numeric ExactDecimal(const std::string& text);

// GiNaC::Digits = kDigits for the guard's lifetime (the library keeps its own setting outside).
class PrecisionGuard {
 public:
  PrecisionGuard();
  ~PrecisionGuard();
  PrecisionGuard(const PrecisionGuard&) = delete;
  PrecisionGuard& operator=(const PrecisionGuard&) = delete;

 private:
  long saved_;
};

// Sign of `value` decided with a tolerance: exact when `value` is rational, otherwise only when
// |value| > 1e-30 · scale (a kDigits-digit evaluation errs by far less). +1, −1, or 0 (undecided).
int Sign(const numeric& value, const numeric& scale);

ExactVector Times(const ExactMatrix& M, const ExactVector& x);
numeric Dot(const ExactVector& a, const ExactVector& b);
numeric Abs(const numeric& x);

// The box P of a spec's parameter ranges (model::Parameter::range, exact), in the order of
// PlantSpec::UncertainParameters(); empty for a nominal spec.
struct ParameterBox {
  std::vector<GiNaC::symbol> symbols;
  std::vector<std::string> names;
  ExactVector lower, upper, nominal;
  std::size_t size() const { return names.size(); }
  // The substitution p ↦ values (one per parameter).
  GiNaC::exmap At(const ExactVector& values) const;
  // The 2^size vertices, bit k of the index choosing upper (1) or lower (0) for parameter k.
  std::vector<ExactVector> Vertices() const;
};
ParameterBox BoxOf(const model::PlantSpec& spec);

// The spec's dynamics with every parameter replaced by its exact value, and their exact partial
// derivatives (GiNaC's diff: the design path's differentiation, not the verifier's).
class PrecisePlant {
 public:
  explicit PrecisePlant(const model::PlantSpec& spec);
  // The plant at one p of the box: the uncertain parameters at `uncertain` (exact numbers, a
  // substitution from ParameterBox::At), the derived ones following, every other at its value.
  PrecisePlant(const model::PlantSpec& spec, const GiNaC::exmap& uncertain);

  // f(x, u) at exact x, u: rational entries where the value is, else kDigits-digit floats.
  ExactVector F(const ExactVector& x, const ExactVector& u) const;
  // [∂f/∂x ∂f/∂u] (n × (n + m)) at (x, u); `rational` says whether every entry is exact.
  ExactMatrix Jacobian(const ExactVector& x, const ExactVector& u, bool* rational) const;

  int n() const { return static_cast<int>(x_.size()); }
  int m() const { return static_cast<int>(u_.size()); }

 private:
  numeric Value(const GiNaC::ex& e, const GiNaC::exmap& point) const;
  void Build(const model::PlantSpec& spec, const GiNaC::exmap& parameters,
             const GiNaC::exmap& uncertain);

  std::vector<GiNaC::ex> f_;
  std::vector<std::vector<GiNaC::ex>> jacobian_;
  std::vector<GiNaC::symbol> x_, u_;
};

}  // namespace stabilis::soak
