// Forward-mode derivatives for the independent verifier: the verifier differentiates the spec's
// expressions itself (never with GiNaC's diff or the design path's tape).
//
//  * Dual<T>: a value and its gradient in d directions. Over Real (real.hpp) at the operating
//    point it gives A = ∂f/∂x and B = ∂f/∂u exactly where the data are rational; over Ball on a
//    box it encloses ∂f/∂u over the box.
//  * Taylor2<T>: a value, its gradient and its Hessian (packed upper triangle) in d directions.
//    Over Ball with the inputs set to a box, every component encloses the value, gradient and
//    Hessian of the expression at *every* point of the box (each rule below is the exact chain
//    or product rule, evaluated in ball arithmetic, hence inclusion isotone).
//
// Rules (u, v jets, φ a scalar function, g = ∇u, H = ∇²u):
//   (uv)' = u'v + uv',  (uv)'' = u''v + uv'' + u'v'ᵀ + v'u'ᵀ
//   φ(u)' = φ'(u) g,    φ(u)'' = φ'(u) H + φ''(u) g gᵀ
// Cost: Taylor2 in d directions holds 1 + d + d(d+1)/2 numbers; a product costs O(d²) of them.
// Entries that are an exact zero (directions a node does not depend on) are skipped, so that an
// unbounded factor (√x at x = 0) does not spread into derivatives that do not involve it.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "stabilis/certify/verify_internal/ball.hpp"
#include "stabilis/certify/verify_internal/real.hpp"

namespace stabilis::certify::verify::internal {

inline bool IsStructuralZero(const Real& x) { return x.IsExactZero(); }
inline bool IsStructuralZero(const Ball& x) { return arb_is_zero(x.get()); }
// The sign of every point of x: +1, −1, or nullopt when x may be 0 (or is not known).
inline std::optional<int> SignOf(const Real& x) {
  if (x.IsExact()) return x.rational().IsZero() ? std::nullopt : std::optional<int>(x.rational().Sign());
  if (x.ball().IsPositive()) return 1;
  if (x.ball().IsNegative()) return -1;
  return std::nullopt;
}
inline std::optional<int> SignOf(const Ball& x) {
  if (x.IsPositive()) return 1;
  if (x.IsNegative()) return -1;
  return std::nullopt;
}
inline Real Unbounded(const Real&) { return Real(Ball::Unbounded()); }
inline Ball Unbounded(const Ball&) { return Ball::Unbounded(); }
inline Real ScalarOf(long k, const Real&) { return Real(Rational(k)); }
inline Ball ScalarOf(long k, const Ball&) { return Ball(static_cast<double>(k)); }

// a·b, skipping exact zeros.
template <typename T>
T TimesOrZero(const T& a, const T& b, const T& zero) {
  if (IsStructuralZero(a) || IsStructuralZero(b)) return zero;
  return a * b;
}

// φ, φ' and φ'' of one scalar function at one value (enclosures over the value's ball).
template <typename T>
struct ScalarDerivatives {
  T f, f1, f2;
};

template <typename T>
ScalarDerivatives<T> DerivativesOf(char function, const T& x) {
  const T one = ScalarOf(1, x), two = ScalarOf(2, x);
  switch (function) {
    case 's': {  // sin
      const T s = Sin(x);
      return {s, Cos(x), -s};
    }
    case 'c': {  // cos
      const T c = Cos(x);
      return {c, -Sin(x), -c};
    }
    case 't': {  // tan: 1 + tan², 2 tan (1 + tan²)
      const T t = Tan(x);
      const T d = one + t * t;
      return {t, d, two * t * d};
    }
    case 'e': {  // exp
      const T e = Exp(x);
      return {e, e, e};
    }
    case 'l': {  // log: 1/x, −1/x²
      const T inv = one / x;
      return {Log(x), inv, -(inv * inv)};
    }
    case 'h': {  // tanh: 1 − t², −2 t (1 − t²)
      const T t = Tanh(x);
      const T d = one - t * t;
      return {t, d, -(two * t * d)};
    }
    case 'a': {  // atan: 1/(1 + x²), −2x/(1 + x²)²
      const T d = one / (one + x * x);
      return {Atan(x), d, -(two * x * d * d)};
    }
    case '|': {  // abs: differentiable only away from 0
      const std::optional<int> sign = SignOf(x);
      if (!sign) return {Abs(x), Unbounded(x), Unbounded(x)};
      return {Abs(x), ScalarOf(*sign, x), ScalarOf(0, x)};
    }
    default:
      return {Unbounded(x), Unbounded(x), Unbounded(x)};
  }
}

// x^q for a rational q: q x^(q−1), q (q−1) x^(q−2).
template <typename T>
ScalarDerivatives<T> PowerDerivatives(const T& x, const Rational& q) {
  const Rational one(1), two(2);
  return {Power(x, q), FromRational(q, x) * Power(x, q - one), FromRational(q * (q - one), x) * Power(x, q - two)};
}

template <typename T>
struct Dual {
  T value;
  std::vector<T> grad;
};

template <typename T>
Dual<T> operator+(const Dual<T>& a, const Dual<T>& b) {
  Dual<T> r{a.value + b.value, a.grad};
  for (std::size_t k = 0; k < r.grad.size(); ++k) {
    if (!IsStructuralZero(b.grad[k])) r.grad[k] = IsStructuralZero(a.grad[k]) ? b.grad[k] : a.grad[k] + b.grad[k];
  }
  return r;
}

template <typename T>
Dual<T> operator*(const Dual<T>& a, const Dual<T>& b) {
  const T zero = ScalarOf(0, a.value);
  Dual<T> r{a.value * b.value, std::vector<T>(a.grad.size(), zero)};
  for (std::size_t k = 0; k < r.grad.size(); ++k) {
    const bool da = !IsStructuralZero(a.grad[k]), db = !IsStructuralZero(b.grad[k]);
    if (da && db) r.grad[k] = a.grad[k] * b.value + a.value * b.grad[k];
    else if (da) r.grad[k] = a.grad[k] * b.value;
    else if (db) r.grad[k] = a.value * b.grad[k];
  }
  return r;
}

template <typename T>
Dual<T> Chain(const Dual<T>& u, const ScalarDerivatives<T>& d) {
  const T zero = ScalarOf(0, u.value);
  Dual<T> r{d.f, std::vector<T>(u.grad.size(), zero)};
  for (std::size_t k = 0; k < r.grad.size(); ++k) r.grad[k] = TimesOrZero(d.f1, u.grad[k], zero);
  return r;
}

template <typename T>
Dual<T> ApplyFunction(char function, const Dual<T>& u) {
  return Chain(u, DerivativesOf(function, u.value));
}
template <typename T>
Dual<T> Power(const Dual<T>& u, const Rational& q) {
  return Chain(u, PowerDerivatives(u.value, q));
}
template <typename T>
Dual<T> FromRational(const Rational& q, const Dual<T>& like) {
  const T zero = ScalarOf(0, like.value);
  return {FromRational(q, like.value), std::vector<T>(like.grad.size(), zero)};
}
template <typename T>
Dual<T> PiLike(const Dual<T>& like) {
  const T zero = ScalarOf(0, like.value);
  return {PiLike(like.value), std::vector<T>(like.grad.size(), zero)};
}

template <typename T>
struct Taylor2 {
  T value;
  std::vector<T> grad;  // d entries
  std::vector<T> hess;  // d(d+1)/2 entries: (i, j), i ≤ j, row by row

  std::size_t dimension() const { return grad.size(); }
  // Index of (i, j), i ≤ j, in hess.
  static std::size_t Index(std::size_t i, std::size_t j, std::size_t d) { return i * d - i * (i + 1) / 2 + j; }
};

template <typename T>
Taylor2<T> operator+(const Taylor2<T>& a, const Taylor2<T>& b) {
  Taylor2<T> r{a.value + b.value, a.grad, a.hess};
  for (std::size_t k = 0; k < r.grad.size(); ++k) {
    if (!IsStructuralZero(b.grad[k])) r.grad[k] = IsStructuralZero(a.grad[k]) ? b.grad[k] : a.grad[k] + b.grad[k];
  }
  for (std::size_t k = 0; k < r.hess.size(); ++k) {
    if (!IsStructuralZero(b.hess[k])) r.hess[k] = IsStructuralZero(a.hess[k]) ? b.hess[k] : a.hess[k] + b.hess[k];
  }
  return r;
}

template <typename T>
Taylor2<T> operator*(const Taylor2<T>& a, const Taylor2<T>& b) {
  const std::size_t d = a.dimension();
  const T zero = ScalarOf(0, a.value);
  Taylor2<T> r{a.value * b.value, std::vector<T>(d, zero), std::vector<T>(a.hess.size(), zero)};
  for (std::size_t k = 0; k < d; ++k) {
    r.grad[k] = TimesOrZero(a.grad[k], b.value, zero);
    if (!IsStructuralZero(b.grad[k])) r.grad[k] = r.grad[k] + a.value * b.grad[k];
  }
  for (std::size_t i = 0; i < d; ++i) {
    for (std::size_t j = i; j < d; ++j) {
      const std::size_t k = Taylor2<T>::Index(i, j, d);
      T h = TimesOrZero(a.hess[k], b.value, zero);
      if (!IsStructuralZero(b.hess[k])) h = h + a.value * b.hess[k];
      if (!IsStructuralZero(a.grad[i]) && !IsStructuralZero(b.grad[j])) h = h + a.grad[i] * b.grad[j];
      if (!IsStructuralZero(b.grad[i]) && !IsStructuralZero(a.grad[j])) h = h + b.grad[i] * a.grad[j];
      r.hess[k] = h;
    }
  }
  return r;
}

template <typename T>
Taylor2<T> Chain(const Taylor2<T>& u, const ScalarDerivatives<T>& s) {
  const std::size_t d = u.dimension();
  const T zero = ScalarOf(0, u.value);
  Taylor2<T> r{s.f, std::vector<T>(d, zero), std::vector<T>(u.hess.size(), zero)};
  for (std::size_t k = 0; k < d; ++k) r.grad[k] = TimesOrZero(s.f1, u.grad[k], zero);
  for (std::size_t i = 0; i < d; ++i) {
    for (std::size_t j = i; j < d; ++j) {
      const std::size_t k = Taylor2<T>::Index(i, j, d);
      T h = TimesOrZero(s.f1, u.hess[k], zero);
      if (!IsStructuralZero(u.grad[i]) && !IsStructuralZero(u.grad[j])) h = h + s.f2 * u.grad[i] * u.grad[j];
      r.hess[k] = h;
    }
  }
  return r;
}

template <typename T>
Taylor2<T> ApplyFunction(char function, const Taylor2<T>& u) {
  return Chain(u, DerivativesOf(function, u.value));
}
template <typename T>
Taylor2<T> Power(const Taylor2<T>& u, const Rational& q) {
  return Chain(u, PowerDerivatives(u.value, q));
}
template <typename T>
Taylor2<T> FromRational(const Rational& q, const Taylor2<T>& like) {
  const T zero = ScalarOf(0, like.value);
  return {FromRational(q, like.value), std::vector<T>(like.grad.size(), zero),
          std::vector<T>(like.hess.size(), zero)};
}
template <typename T>
Taylor2<T> PiLike(const Taylor2<T>& like) {
  const T zero = ScalarOf(0, like.value);
  return {PiLike(like.value), std::vector<T>(like.grad.size(), zero), std::vector<T>(like.hess.size(), zero)};
}

// Scalar types: the function alone (codes as in DerivativesOf).
template <typename T>
T ApplyFunction(char function, const T& x) {
  switch (function) {
    case 's': return Sin(x);
    case 'c': return Cos(x);
    case 't': return Tan(x);
    case 'e': return Exp(x);
    case 'l': return Log(x);
    case 'h': return Tanh(x);
    case 'a': return Atan(x);
    case '|': return Abs(x);
    default: return Unbounded(x);
  }
}

}  // namespace stabilis::certify::verify::internal
