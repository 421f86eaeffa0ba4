// The verifier's point values: an exact rational where the arithmetic keeps it one, a ball
// enclosure otherwise.
//
// The spec's data are decimals (exact rationals), the stored operating point and gains are
// doubles (dyadic rationals), so f(x*, u*), A = ∂f/∂x and B = ∂f/∂u are exact rationals for
// every plant built from + − × ÷ and integer powers, and the certificate's linear part can then
// be proven in ℚ. A transcendental function of a non-trivial argument (sin 0.3) turns the value
// into a 128-bit ball; the exact special values that keep a value rational (sin 0, cos 0,
// exp 0, log 1, abs, roots of perfect powers) are kept exact.
#pragma once

#include <optional>
#include <utility>

#include "stabilis/certify/verify_internal/ball.hpp"

namespace stabilis::certify::verify::internal {

class Real {
 public:
  Real() : exact_(Rational()), ball_(0.0) {}
  explicit Real(Rational q) : exact_(std::move(q)) { ball_ = Ball(*exact_); }
  explicit Real(Ball b) : ball_(std::move(b)) {}

  bool IsExact() const { return exact_.has_value(); }
  // @pre IsExact()
  const Rational& rational() const { return *exact_; }
  // An enclosure of the value (a point or a tiny ball when exact).
  const Ball& ball() const { return ball_; }
  bool IsExactZero() const { return exact_ && exact_->IsZero(); }
  bool IsExactOne() const { return exact_ && exact_->IsOne(); }

 private:
  std::optional<Rational> exact_;
  Ball ball_;
};

Real operator+(const Real& a, const Real& b);
Real operator-(const Real& a, const Real& b);
Real operator-(const Real& a);
Real operator*(const Real& a, const Real& b);
Real operator/(const Real& a, const Real& b);  // an exact zero divisor gives an unbounded ball
inline Real& operator+=(Real& a, const Real& b) { return a = a + b; }
inline Real& operator-=(Real& a, const Real& b) { return a = a - b; }
inline Real& operator*=(Real& a, const Real& b) { return a = a * b; }
Real Power(const Real& a, long e);
Real Power(const Real& a, const Rational& q);
Real Sqrt(const Real& a);
Real Exp(const Real& a);
Real Log(const Real& a);
Real Sin(const Real& a);
Real Cos(const Real& a);
Real Tan(const Real& a);
Real Tanh(const Real& a);
Real Atan(const Real& a);
Real Abs(const Real& a);

// The constants the expression evaluator needs, per number type (see expression_tree.hpp).
inline Real FromRational(const Rational& q, const Real&) { return Real(q); }
inline Real PiLike(const Real&) { return Real(Ball::Pi()); }
inline Ball FromRational(const Rational& q, const Ball&) { return Ball(q); }
inline Ball PiLike(const Ball&) { return Ball::Pi(); }

}  // namespace stabilis::certify::verify::internal
