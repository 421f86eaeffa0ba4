// Ball arithmetic for the independent verifier: a value type over Arb's arb_t (midpoint-radius
// enclosures with rigorous error bounds, F. Johansson, IEEE Trans. Comput. 66 (2017) 1281–1292)
// and an exact rational over FLINT's fmpq.
//
// Why Arb rather than MPFI or the design path's Boost.Interval: the verifier must not share the
// designer's enclosure code (DESIGN.md), and of the two validated libraries Debian packages, Arb
// has proven error bounds for every function of the spec grammar (sin … atan, including
// argument reduction of large arguments), balls whose radius is a cheap 30-bit magnitude so
// that 128-bit midpoints cost little more than doubles, and its own rational type (FLINT's
// fmpq) so that exact evaluation shares nothing with GiNaC's CLN either.
//
// Every operation encloses the exact result of the operation on every point of the operands.
// Domain errors (log of a ball reaching 0, a division by a ball containing 0, ...) give a
// non-finite ball; callers test IsFinite() and report the enclosure as unbounded.
//
// Private to lib/stabilis/certify/verify_*: include only from .cpp files (Arb's C headers
// define short names such as ulong and slong).
#pragma once

#include <arb.h>
#include <flint/fmpq.h>

#include <string>

namespace stabilis::certify::verify::internal {

// Working precision of every ball operation, in bits (midpoints carry 128 bits; the inputs, doubles
// and decimal rationals, are exact or within 2^-128 relative).
inline constexpr slong kBallPrecision = 128;

// An exact rational number (FLINT fmpq), value semantics.
class Rational {
 public:
  Rational() { fmpq_init(q_); }
  Rational(long numerator, long denominator = 1);
  // The exact value of a finite double. @pre std::isfinite(x).
  static Rational FromDouble(double x);
  // From "p/q" or "p" in base 10. Returns false (and leaves *out unchanged) on anything else.
  static bool FromString(const std::string& text, Rational* out);
  Rational(const Rational& other) { fmpq_init(q_); fmpq_set(q_, other.q_); }
  Rational(Rational&& other) noexcept { fmpq_init(q_); fmpq_swap(q_, other.q_); }
  Rational& operator=(const Rational& other) {
    fmpq_set(q_, other.q_);
    return *this;
  }
  Rational& operator=(Rational&& other) noexcept {
    fmpq_swap(q_, other.q_);
    return *this;
  }
  ~Rational() { fmpq_clear(q_); }

  const fmpq* get() const { return q_; }
  fmpq* get() { return q_; }
  int Sign() const { return fmpq_sgn(q_); }
  bool IsZero() const { return fmpq_is_zero(q_); }
  bool IsOne() const { return fmpq_is_one(q_); }
  bool IsInteger() const { return fmpz_is_one(fmpq_denref(q_)); }
  // "p/q" (or "p"), base 10.
  std::string ToString() const;
  // The double nearest to the value, for display only.
  double ToDoubleApproximation() const;

 private:
  fmpq_t q_;
};

Rational operator+(const Rational& a, const Rational& b);
Rational operator-(const Rational& a, const Rational& b);
Rational operator-(const Rational& a);
Rational operator*(const Rational& a, const Rational& b);
// @pre !b.IsZero()
Rational operator/(const Rational& a, const Rational& b);
bool operator==(const Rational& a, const Rational& b);
bool operator<(const Rational& a, const Rational& b);
inline bool operator<=(const Rational& a, const Rational& b) { return !(b < a); }
inline bool operator>=(const Rational& a, const Rational& b) { return !(a < b); }
// a^e for an integer e (a ≠ 0 when e < 0).
Rational Power(const Rational& a, long e);
Rational Abs(const Rational& a);

// A real ball [m ± r] (Arb arb_t), value semantics.
class Ball {
 public:
  Ball() { arb_init(b_); }
  // The exact double x (a point).
  explicit Ball(double x) {
    arb_init(b_);
    arb_set_d(b_, x);
  }
  // The rational q, enclosed at kBallPrecision.
  explicit Ball(const Rational& q) {
    arb_init(b_);
    arb_set_fmpq(b_, q.get(), kBallPrecision);
  }
  Ball(const Ball& other) {
    arb_init(b_);
    arb_set(b_, other.b_);
  }
  Ball(Ball&& other) noexcept {
    arb_init(b_);
    arb_swap(b_, other.b_);
  }
  Ball& operator=(const Ball& other) {
    arb_set(b_, other.b_);
    return *this;
  }
  Ball& operator=(Ball&& other) noexcept {
    arb_swap(b_, other.b_);
    return *this;
  }
  ~Ball() { arb_clear(b_); }

  // [center − radius, center + radius] with both doubles exact and radius ≥ 0 (rounded up).
  static Ball Around(double center, double radius);
  // The smallest ball Arb makes around [lower, upper]. @pre lower ≤ upper, both finite.
  static Ball Hull(double lower, double upper);
  // Every point of a and b.
  static Ball Union(const Ball& a, const Ball& b);
  static Ball Pi();
  // [-inf, inf]: the value of something that could not be enclosed.
  static Ball Unbounded();

  arb_ptr get() { return b_; }
  arb_srcptr get() const { return b_; }

  bool IsFinite() const { return arb_is_finite(b_); }
  bool IsExact() const { return arb_is_exact(b_); }
  bool ContainsZero() const { return arb_contains_zero(b_); }
  bool IsPositive() const { return arb_is_positive(b_); }  // every point > 0
  bool IsNonnegative() const { return arb_is_nonnegative(b_); }
  bool IsNegative() const { return arb_is_negative(b_); }
  // Doubles that bound every point (±inf when the ball is not finite).
  double Upper() const;
  double Lower() const;
  // A double ≥ |x| for every point x.
  double MagnitudeUpper() const;
  // A double ≤ |x| for every point x (0 when the ball contains 0).
  double MagnitudeLower() const;
  // The double nearest to the midpoint (display, starting values; never a proof).
  double Mid() const;
  // "[m +/- r]" with 8 digits, for messages.
  std::string ToString() const;

 private:
  arb_t b_;
};

Ball operator+(const Ball& a, const Ball& b);
Ball operator-(const Ball& a, const Ball& b);
Ball operator-(const Ball& a);
Ball operator*(const Ball& a, const Ball& b);
Ball operator/(const Ball& a, const Ball& b);
inline Ball& operator+=(Ball& a, const Ball& b) { return a = a + b; }
inline Ball& operator-=(Ball& a, const Ball& b) { return a = a - b; }
inline Ball& operator*=(Ball& a, const Ball& b) { return a = a * b; }
// a^e for an integer e; a^q for a rational q (a ≥ 0 required when q is not an integer).
Ball Power(const Ball& a, long e);
Ball Power(const Ball& a, const Rational& q);
Ball Square(const Ball& a);
Ball Sqrt(const Ball& a);
Ball Exp(const Ball& a);
Ball Log(const Ball& a);
Ball Sin(const Ball& a);
Ball Cos(const Ball& a);
Ball Tan(const Ball& a);
Ball Tanh(const Ball& a);
Ball Atan(const Ball& a);
Ball Abs(const Ball& a);
Ball Max(const Ball& a, const Ball& b);
Ball Min(const Ball& a, const Ball& b);

// Proven comparisons: true only when it holds for every pair of points.
inline bool DefinitelyLess(const Ball& a, const Ball& b) { return arb_lt(a.get(), b.get()); }
inline bool DefinitelyLessEqual(const Ball& a, const Ball& b) { return arb_le(a.get(), b.get()); }

}  // namespace stabilis::certify::verify::internal
