#include "stabilis/certify/verify_internal/rational.hpp"

#include <cln/integer.h>
#include <cln/rational.h>

#include <cassert>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>

namespace stabilis::certify::verify::internal {
namespace {

cln::cl_RA PowerOfTwo(long exponent) {
  const cln::cl_I one = 1;
  if (exponent >= 0) return cln::ash(one, exponent);
  return cln::cl_RA(1) / cln::ash(one, -exponent);
}

cln::cl_RA PowerOfTen(long exponent) {
  cln::cl_I p = 1;
  const long k = exponent >= 0 ? exponent : -exponent;
  for (long i = 0; i < k; ++i) p = p * 10;
  if (exponent >= 0) return p;
  return cln::cl_RA(1) / p;
}

}  // namespace

cln::cl_RA RationalFromDouble(double x) {
  assert(std::isfinite(x));
  if (x == 0.0) return 0;
  int exponent = 0;
  const double fraction =
      std::frexp(x, &exponent);  // x = fraction·2^exponent, 0.5 ≤ |fraction| < 1
  // 53 bits of fraction make an integer exactly representable in int64_t.
  const auto mantissa = static_cast<std::int64_t>(std::ldexp(fraction, 53));
  return cln::cl_RA(cln::cl_I(static_cast<long long>(mantissa))) * PowerOfTwo(long{exponent} - 53);
}

bool RationalFromDecimal(std::string_view text, cln::cl_RA* value) {
  std::size_t i = 0;
  const std::size_t n = text.size();
  while (i < n && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  bool negative = false;
  if (i < n && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  cln::cl_I digits = 0;
  long scale = 0;  // value = digits·10^(−scale)·10^exponent
  std::size_t count = 0;
  for (; i < n && std::isdigit(static_cast<unsigned char>(text[i])); ++i, ++count) {
    digits = digits * 10 + (text[i] - '0');
  }
  if (i < n && text[i] == '.') {
    ++i;
    for (; i < n && std::isdigit(static_cast<unsigned char>(text[i])); ++i, ++count, ++scale) {
      digits = digits * 10 + (text[i] - '0');
    }
  }
  if (count == 0) return false;
  long exponent = 0;
  if (i < n && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    bool exponent_negative = false;
    if (i < n && (text[i] == '+' || text[i] == '-')) exponent_negative = text[i++] == '-';
    std::size_t exponent_digits = 0;
    for (; i < n && std::isdigit(static_cast<unsigned char>(text[i])); ++i, ++exponent_digits) {
      if (exponent > 100000) return false;  // absurd exponents are malformed input, not numbers
      exponent = exponent * 10 + (text[i] - '0');
    }
    if (exponent_digits == 0) return false;
    if (exponent_negative) exponent = -exponent;
  }
  while (i < n && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  if (i != n) return false;
  cln::cl_RA q = cln::cl_RA(digits) * PowerOfTen(exponent - scale);
  *value = negative ? cln::cl_RA(-q) : q;
  return true;
}

DoubleEnclosure Enclose(const cln::cl_RA& q) {
  constexpr double kMax = std::numeric_limits<double>::max();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  static const cln::cl_RA kMaxRational = RationalFromDouble(kMax);
  if (q > kMaxRational) return {kMax, kInf};
  if (q < -kMaxRational) return {-kInf, -kMax};
  // Below the normal range the doubles are the multiples k·2^-1074 of the smallest subnormal:
  // take k = ⌊q·2^1074⌋ exactly (|k| < 2^52). Correcting double_approx one ulp at a time from 0
  // would take up to 2^52 steps there (a hostile φ = 1e-310 hung the verifier).
  static const cln::cl_RA kMinNormal = RationalFromDouble(std::numeric_limits<double>::min());
  if (q < kMinNormal && q > -kMinNormal) {
    const cln::cl_RA scaled = q * cln::expt(cln::cl_RA(2), 1074);
    const cln::cl_I k = cln::floor1(scaled);
    const double lo = std::ldexp(cln::double_approx(k), -1074);
    return scaled == k ? DoubleEnclosure{lo, lo} : DoubleEnclosure{lo, std::ldexp(cln::double_approx(k + 1), -1074)};
  }
  double d = cln::double_approx(q);
  if (!std::isfinite(d)) d = q > 0 ? kMax : -kMax;
  DoubleEnclosure e{d, d};
  // double_approx is close but not promised to be correctly rounded: correct it exactly.
  while (RationalFromDouble(e.lo) > q) e.lo = std::nextafter(e.lo, -kInf);
  while (RationalFromDouble(e.hi) < q) e.hi = std::nextafter(e.hi, kInf);
  if (RationalFromDouble(e.lo) == q) e.hi = e.lo;
  if (RationalFromDouble(e.hi) == q) e.lo = e.hi;
  if (e.lo != e.hi) {
    // Tighten to adjacent doubles (the loops above move at most a few ulps).
    while (RationalFromDouble(std::nextafter(e.lo, kInf)) <= q &&
           std::nextafter(e.lo, kInf) < e.hi) {
      e.lo = std::nextafter(e.lo, kInf);
    }
    while (RationalFromDouble(std::nextafter(e.hi, -kInf)) >= q &&
           std::nextafter(e.hi, -kInf) > e.lo) {
      e.hi = std::nextafter(e.hi, -kInf);
    }
  }
  return e;
}

}  // namespace stabilis::certify::verify::internal
