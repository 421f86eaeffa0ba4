#include "stabilis/certify/verify_internal/real.hpp"

#include <flint/fmpz.h>

namespace stabilis::certify::verify::internal {
namespace {

// The exact k-th root of a non-negative integer, when it has one.
bool ExactRoot(const fmpz_t a, ulong k, fmpz_t root) {
  if (fmpz_sgn(a) < 0) return false;
  fmpz_root(root, a, static_cast<slong>(k));
  fmpz_t back;
  fmpz_init(back);
  fmpz_pow_ui(back, root, k);
  const bool exact = fmpz_equal(back, a);
  fmpz_clear(back);
  return exact;
}

// q^(p/k) exactly when q ≥ 0 is a perfect k-th power (k > 0).
std::optional<Rational> ExactRationalPower(const Rational& q, const Rational& exponent) {
  if (!fmpz_fits_si(fmpq_numref(exponent.get())) || !fmpz_abs_fits_ui(fmpq_denref(exponent.get()))) {
    return std::nullopt;
  }
  const slong p = fmpz_get_si(fmpq_numref(exponent.get()));
  const ulong k = fmpz_get_ui(fmpq_denref(exponent.get()));
  if (q.Sign() < 0 || k > 64) return std::nullopt;
  if (q.IsZero()) return p > 0 ? std::optional<Rational>(Rational()) : std::nullopt;
  Rational root;
  if (!ExactRoot(fmpq_numref(q.get()), k, fmpq_numref(root.get())) ||
      !ExactRoot(fmpq_denref(q.get()), k, fmpq_denref(root.get()))) {
    return std::nullopt;
  }
  return Power(root, p);
}

}  // namespace

Real operator+(const Real& a, const Real& b) {
  if (a.IsExact() && b.IsExact()) return Real(a.rational() + b.rational());
  return Real(a.ball() + b.ball());
}

Real operator-(const Real& a, const Real& b) {
  if (a.IsExact() && b.IsExact()) return Real(a.rational() - b.rational());
  return Real(a.ball() - b.ball());
}

Real operator-(const Real& a) { return a.IsExact() ? Real(-a.rational()) : Real(-a.ball()); }

Real operator*(const Real& a, const Real& b) {
  // 0·x = 0 for every finite x (an unbounded ball, a value that could not be enclosed, stays so).
  if ((a.IsExactZero() && b.ball().IsFinite()) || (b.IsExactZero() && a.ball().IsFinite())) return Real(Rational());
  if (a.IsExact() && b.IsExact()) return Real(a.rational() * b.rational());
  return Real(a.ball() * b.ball());
}

Real operator/(const Real& a, const Real& b) {
  if (b.IsExactZero()) return Real(Ball::Unbounded());
  if (a.IsExact() && b.IsExact()) return Real(a.rational() / b.rational());
  return Real(a.ball() / b.ball());
}

Real Power(const Real& a, long e) {
  if (a.IsExact() && (e >= 0 || !a.rational().IsZero())) return Real(Power(a.rational(), e));
  if (a.IsExact()) return Real(Ball::Unbounded());  // 0^(negative)
  return Real(Power(a.ball(), e));
}

Real Power(const Real& a, const Rational& q) {
  if (q.IsInteger() && fmpz_fits_si(fmpq_numref(q.get()))) return Power(a, fmpz_get_si(fmpq_numref(q.get())));
  if (a.IsExact()) {
    if (auto exact = ExactRationalPower(a.rational(), q)) return Real(*exact);
  }
  return Real(Power(a.ball(), q));
}

Real Sqrt(const Real& a) { return Power(a, Rational(1, 2)); }

Real Exp(const Real& a) { return a.IsExactZero() ? Real(Rational(1)) : Real(Exp(a.ball())); }
Real Log(const Real& a) { return a.IsExactOne() ? Real(Rational()) : Real(Log(a.ball())); }
Real Sin(const Real& a) { return a.IsExactZero() ? Real(Rational()) : Real(Sin(a.ball())); }
Real Cos(const Real& a) { return a.IsExactZero() ? Real(Rational(1)) : Real(Cos(a.ball())); }
Real Tan(const Real& a) { return a.IsExactZero() ? Real(Rational()) : Real(Tan(a.ball())); }
Real Tanh(const Real& a) { return a.IsExactZero() ? Real(Rational()) : Real(Tanh(a.ball())); }
Real Atan(const Real& a) { return a.IsExactZero() ? Real(Rational()) : Real(Atan(a.ball())); }
Real Abs(const Real& a) { return a.IsExact() ? Real(Abs(a.rational())) : Real(Abs(a.ball())); }

}  // namespace stabilis::certify::verify::internal
