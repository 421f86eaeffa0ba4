#include "stabilis/certify/verify_internal/ball.hpp"

#include <flint/fmpz.h>

#include <cmath>
#include <limits>

namespace stabilis::certify::verify::internal {
namespace {

constexpr double kBallInfinity = std::numeric_limits<double>::infinity();

// Frees a string FLINT allocated.
std::string TakeString(char* text) {
  std::string s(text);
  flint_free(text);
  return s;
}

template <typename F>
Ball Unary(const Ball& a, F f) {
  Ball r;
  f(r.get(), a.get(), kBallPrecision);
  return r;
}

template <typename F>
Ball Binary(const Ball& a, const Ball& b, F f) {
  Ball r;
  f(r.get(), a.get(), b.get(), kBallPrecision);
  return r;
}

template <typename F>
Rational RationalBinary(const Rational& a, const Rational& b, F f) {
  Rational r;
  f(r.get(), a.get(), b.get());
  return r;
}

}  // namespace

Rational::Rational(long numerator, long denominator) {
  fmpq_init(q_);
  fmpq_set_si(q_, numerator, static_cast<ulong>(denominator));
}

Rational Rational::FromDouble(double x) {
  arf_t f;
  arf_init(f);
  arf_set_d(f, x);
  Rational q;
  arf_get_fmpq(q.q_, f);
  arf_clear(f);
  return q;
}

bool Rational::FromString(const std::string& text, Rational* out) {
  Rational q;
  if (text.empty() || fmpq_set_str(q.q_, text.c_str(), 10) != 0) return false;
  if (fmpz_is_zero(fmpq_denref(q.q_))) return false;
  fmpq_canonicalise(q.q_);
  *out = std::move(q);
  return true;
}

std::string Rational::ToString() const { return TakeString(fmpq_get_str(nullptr, 10, q_)); }

double Rational::ToDoubleApproximation() const {
  arb_t b;
  arb_init(b);
  arb_set_fmpq(b, q_, 64);
  const double d = arf_get_d(arb_midref(b), ARF_RND_NEAR);
  arb_clear(b);
  return d;
}

Rational operator+(const Rational& a, const Rational& b) { return RationalBinary(a, b, fmpq_add); }
Rational operator-(const Rational& a, const Rational& b) { return RationalBinary(a, b, fmpq_sub); }
Rational operator-(const Rational& a) {
  Rational r;
  fmpq_neg(r.get(), a.get());
  return r;
}
Rational operator*(const Rational& a, const Rational& b) { return RationalBinary(a, b, fmpq_mul); }
Rational operator/(const Rational& a, const Rational& b) { return RationalBinary(a, b, fmpq_div); }
bool operator==(const Rational& a, const Rational& b) { return fmpq_equal(a.get(), b.get()); }
bool operator<(const Rational& a, const Rational& b) { return fmpq_cmp(a.get(), b.get()) < 0; }

Rational Power(const Rational& a, long e) {
  Rational r;
  fmpq_pow_si(r.get(), a.get(), e);
  return r;
}

Rational Abs(const Rational& a) {
  Rational r;
  fmpq_abs(r.get(), a.get());
  return r;
}

Ball Ball::Around(double center, double radius) {
  Ball b(center);
  mag_set_d(arb_radref(b.b_), std::fabs(radius));  // mag_set_d rounds up
  return b;
}

Ball Ball::Hull(double lower, double upper) {
  Ball b;
  arf_t lo, hi;
  arf_init(lo);
  arf_init(hi);
  arf_set_d(lo, lower);
  arf_set_d(hi, upper);
  arb_set_interval_arf(b.b_, lo, hi, kBallPrecision);
  arf_clear(lo);
  arf_clear(hi);
  return b;
}

Ball Ball::Union(const Ball& a, const Ball& b) { return Binary(a, b, arb_union); }

Ball Ball::Pi() {
  Ball b;
  arb_const_pi(b.b_, kBallPrecision);
  return b;
}

Ball Ball::Unbounded() {
  Ball b;
  arb_indeterminate(b.b_);
  return b;
}

double Ball::Upper() const {
  if (!IsFinite()) return kBallInfinity;
  arf_t u;
  arf_init(u);
  arb_get_ubound_arf(u, b_, kBallPrecision);
  const double d = arf_get_d(u, ARF_RND_CEIL);
  arf_clear(u);
  return d;
}

double Ball::Lower() const {
  if (!IsFinite()) return -kBallInfinity;
  arf_t l;
  arf_init(l);
  arb_get_lbound_arf(l, b_, kBallPrecision);
  const double d = arf_get_d(l, ARF_RND_FLOOR);
  arf_clear(l);
  return d;
}

double Ball::MagnitudeUpper() const {
  if (!IsFinite()) return kBallInfinity;
  arf_t u;
  arf_init(u);
  arb_get_abs_ubound_arf(u, b_, kBallPrecision);
  const double d = arf_get_d(u, ARF_RND_CEIL);
  arf_clear(u);
  return d;
}

double Ball::MagnitudeLower() const {
  if (!IsFinite()) return 0.0;
  arf_t l;
  arf_init(l);
  arb_get_abs_lbound_arf(l, b_, kBallPrecision);
  const double d = arf_get_d(l, ARF_RND_FLOOR);
  arf_clear(l);
  return d;
}

double Ball::Mid() const { return arf_get_d(arb_midref(b_), ARF_RND_NEAR); }

std::string Ball::ToString() const { return TakeString(arb_get_str(b_, 8, 0)); }

Ball operator+(const Ball& a, const Ball& b) { return Binary(a, b, arb_add); }
Ball operator-(const Ball& a, const Ball& b) { return Binary(a, b, arb_sub); }
Ball operator-(const Ball& a) {
  Ball r;
  arb_neg(r.get(), a.get());
  return r;
}
Ball operator*(const Ball& a, const Ball& b) { return Binary(a, b, arb_mul); }
Ball operator/(const Ball& a, const Ball& b) { return Binary(a, b, arb_div); }

namespace {

Ball PowerOfBall(const Ball& a, long e) {
  Ball r;
  fmpz_t z;
  fmpz_init(z);
  fmpz_set_si(z, e);
  arb_pow_fmpz(r.get(), a.get(), z, kBallPrecision);
  fmpz_clear(z);
  return r;
}

}  // namespace

// Arb's power is a midpoint-radius product, which over a wide ball loses what the interval of x^e
// knows: (0 ± r)² comes back as 0 ± r² (so J13 + M x3² over a sub-box held 0, and the manipulator's
// 1/(J13 + M x3²) was unbounded on every sub-box whose x3 spans 0), and (1 ± 1)³ as 1 ± 7. So the
// result is intersected with the exact range of x^e over the ball's double endpoints [lo, hi]
// (monotone on each side of 0): [lo^e, hi^e] for an odd e > 0, [min(|lo|, |hi|)^e or 0, max^e] for
// an even one, the endpoints' hull for e < 0 when 0 ∉ [lo, hi]. Both are enclosures, hence their
// intersection; a narrow ball keeps Arb's (the endpoints' hull is then the wider one).
Ball Power(const Ball& a, long e) {
  Ball r = PowerOfBall(a, e);
  const double lo = a.Lower(), hi = a.Upper();
  if (e == 0 || !r.IsFinite() || !std::isfinite(lo) || !std::isfinite(hi)) return r;
  const bool spans_zero = lo <= 0 && hi >= 0;
  if (e < 0 && spans_zero) return r;
  Ball range = Ball::Union(PowerOfBall(Ball(lo), e), PowerOfBall(Ball(hi), e));
  if (e > 0 && e % 2 == 0 && spans_zero) range = Ball::Union(Ball(0.0), range);
  Ball both;
  // The intersection is rounded to a ball again (its radius to 30 bits, Arb's mag_t), so where
  // Arb's own ball was already the narrower, that one is kept.
  if (arb_intersection(both.get(), r.get(), range.get(), kBallPrecision) &&
      mag_cmp(arb_radref(both.get()), arb_radref(r.get())) < 0) {
    r = both;
  }
  // That rounding leaves the hull [0, m] with a lower end of about −1e−10·m: an even power is
  // clipped to its nonnegative part.
  if (e > 0 && e % 2 == 0 && !r.IsNonnegative()) arb_nonnegative_part(r.get(), r.get());
  return r;
}

Ball Power(const Ball& a, const Rational& q) {
  if (q.IsInteger() && fmpz_fits_si(fmpq_numref(q.get()))) return Power(a, fmpz_get_si(fmpq_numref(q.get())));
  if (!a.IsNonnegative()) return Ball::Unbounded();  // a real power of a negative number
  Ball r;
  arb_pow_fmpq(r.get(), a.get(), q.get(), kBallPrecision);
  return r;
}

Ball Square(const Ball& a) { return Power(a, 2); }
Ball Sqrt(const Ball& a) { return a.IsNonnegative() ? Unary(a, arb_sqrt) : Ball::Unbounded(); }
Ball Exp(const Ball& a) { return Unary(a, arb_exp); }
Ball Log(const Ball& a) { return a.IsPositive() ? Unary(a, arb_log) : Ball::Unbounded(); }
Ball Sin(const Ball& a) { return Unary(a, arb_sin); }
Ball Cos(const Ball& a) { return Unary(a, arb_cos); }
Ball Tan(const Ball& a) { return Unary(a, arb_tan); }
Ball Tanh(const Ball& a) { return Unary(a, arb_tanh); }
Ball Atan(const Ball& a) { return Unary(a, arb_atan); }
Ball Abs(const Ball& a) {
  Ball r;
  arb_abs(r.get(), a.get());
  return r;
}
Ball Max(const Ball& a, const Ball& b) { return Binary(a, b, arb_max); }
Ball Min(const Ball& a, const Ball& b) { return Binary(a, b, arb_min); }

}  // namespace stabilis::certify::verify::internal
