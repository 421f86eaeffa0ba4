// The symbolic plant ẋ = f(x, u, p), y = h(x, p) of a spec, with its exact Jacobians.
//
// Notation (Rubio 2018 eqs. (1), (5)-(6)): x ∈ ℝⁿ states, u ∈ ℝᵐ inputs, p parameters;
// A = ∂f/∂x and B = ∂f/∂u at an operating point (x*, u*), C = ∂h/∂x. Every matrix is held
// twice: symbolically over the parameter names (for display, e.g. B₁₃ = −2RmTmKrAc/VA) and
// with the parameters replaced by their exact values (rational when the spec's data are), so
// evaluation at a rational point is exact and the verifier can work in ℚ.
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::model {

// A dense matrix of GiNaC expressions, row-major.
struct ExprMatrix {
  int rows = 0, cols = 0;
  std::vector<GiNaC::ex> entries;
  ExprMatrix() = default;
  ExprMatrix(int r, int c) : rows(r), cols(c), entries(static_cast<size_t>(r) * c, 0) {}
  GiNaC::ex& operator()(int i, int j) { return entries[static_cast<size_t>(i) * cols + j]; }
  const GiNaC::ex& operator()(int i, int j) const {
    return entries[static_cast<size_t>(i) * cols + j];
  }
};

enum class TextFormat { kPlain, kLatex };

class PlantModel {
 public:
  explicit PlantModel(const PlantSpec& spec);

  int n() const { return static_cast<int>(x_.size()); }
  int m() const { return static_cast<int>(u_.size()); }
  int p() const { return static_cast<int>(h_.size()); }
  const std::vector<GiNaC::symbol>& x() const { return x_; }
  const std::vector<GiNaC::symbol>& u() const { return u_; }
  const std::vector<std::string>& state_names() const { return state_names_; }
  const std::vector<std::string>& input_names() const { return input_names_; }

  // With parameter symbols kept (display).
  const std::vector<GiNaC::ex>& f_symbolic() const { return f_sym_; }
  const ExprMatrix& dfdx_symbolic() const { return dfdx_sym_; }
  const ExprMatrix& dfdu_symbolic() const { return dfdu_sym_; }
  const ExprMatrix& dhdx_symbolic() const { return dhdx_sym_; }
  // With parameters replaced by their exact values: functions of x and u only.
  const std::vector<GiNaC::ex>& f() const { return f_; }
  const std::vector<GiNaC::ex>& h() const { return h_; }
  const ExprMatrix& dfdx() const { return dfdx_; }
  const ExprMatrix& dfdu() const { return dfdu_; }
  const ExprMatrix& dhdx() const { return dhdx_; }

  // Substitution x → x_star, u → u_star (exact values).
  GiNaC::exmap PointMap(const std::vector<GiNaC::ex>& x_star,
                        const std::vector<GiNaC::ex>& u_star) const;

  // Evaluates an expression matrix exactly at a point; entries stay exact (rational when the
  // data are). Then as doubles, correctly rounded from the exact value where it is rational.
  static ExprMatrix Substitute(const ExprMatrix& M, const GiNaC::exmap& at);
  static Eigen::MatrixXd ToDouble(const ExprMatrix& M);
  static Eigen::VectorXd ToDouble(const std::vector<GiNaC::ex>& v);
  // True when every entry is a rational number (so exact verification applies).
  static bool IsRational(const ExprMatrix& M);

  static std::string ToText(const GiNaC::ex& e, TextFormat format = TextFormat::kPlain);

 private:
  std::vector<GiNaC::symbol> x_, u_;
  std::vector<std::string> state_names_, input_names_;
  std::vector<GiNaC::ex> f_sym_, h_sym_, f_, h_;
  ExprMatrix dfdx_sym_, dfdu_sym_, dhdx_sym_, dfdx_, dfdu_, dhdx_;
};

// The exact rational value of a finite double (every double is m·2^e with integer m).
GiNaC::numeric ExactRational(double value);

// Converts an exact real number (or an expression that evaluates to one) to the nearest double.
double ToDouble(const GiNaC::ex& value);

}  // namespace stabilis::model
