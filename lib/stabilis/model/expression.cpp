#include "stabilis/model/expression.hpp"

#include <algorithm>
#include <cctype>
#include <exception>
#include <sstream>
#include <utility>
#include <vector>

namespace stabilis::model {
namespace {

bool IsNameStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool IsNameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
bool IsDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

// Limits that keep a few bytes of input from costing minutes or gigabytes or overflowing the
// stack (tools/fuzz/RESULTS.md). No physical model comes near them.
// - Nesting: parentheses, unary signs and exponents nest at most this deep (the parser is
//   recursive; 10^4 '(' would overflow the stack).
constexpr int kMaxNesting = 256;
// - Exact powers: GiNaC computes n^k of numbers at once, also inside products ((2*x)^k is
//   2^k*x^k). A power is refused when |k| times the bit length of the largest number in the
//   base exceeds this (2^65536 and 10^19728 are about the largest allowed; (1e4000*x)^5 is not).
constexpr int kMaxPowerBits = 65536;
// - Powers of non-numbers: |k| <= this, so that x^1000000 or (x + 1)^1000000 never reaches a
//   later expand() (operating points, linearization) as an exponential blowup.
constexpr int kMaxSymbolicExponent = 1000;

// Bit length of the largest numerator or denominator of the numbers in `e` (real and imaginary
// parts); 0 if there are none.
long MaxNumberBits(const GiNaC::ex& e) {
  if (GiNaC::is_a<GiNaC::numeric>(e)) {
    const GiNaC::numeric& n = GiNaC::ex_to<GiNaC::numeric>(e);
    long bits = 0;
    for (const GiNaC::numeric& part : {n.real(), n.imag()}) {
      if (!part.is_rational()) continue;  // (the parser makes no floats)
      bits = std::max<long>(bits, part.numer().int_length());
      bits = std::max<long>(bits, part.denom().int_length());
    }
    return bits;
  }
  long bits = 0;
  for (size_t i = 0; i < e.nops(); ++i) bits = std::max(bits, MaxNumberBits(e.op(i)));
  return bits;
}

// Length of the decimal literal at the start of `s` (no sign), 0 if there is none.
size_t ScanDecimal(std::string_view s) {
  size_t i = 0;
  while (i < s.size() && IsDigit(s[i])) ++i;
  size_t int_digits = i;
  size_t frac_digits = 0;
  if (i < s.size() && s[i] == '.') {
    size_t j = i + 1;
    while (j < s.size() && IsDigit(s[j])) ++j;
    frac_digits = j - i - 1;
    if (int_digits + frac_digits == 0) return 0;
    i = j;
  }
  if (int_digits + frac_digits == 0) return 0;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    size_t j = i + 1;
    if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
    size_t k = j;
    while (k < s.size() && IsDigit(s[k])) ++k;
    if (k > j) i = k;  // otherwise the 'e' is not part of the number
  }
  return i;
}

class Parser {
 public:
  Parser(std::string_view text, SourcePosition where, const SymbolLookup& lookup)
      : text_(text), where_(std::move(where)), lookup_(lookup) {}

  GiNaC::ex Parse() {
    Skip();
    if (pos_ == text_.size()) Fail(pos_, "expected an expression, found nothing");
    GiNaC::ex e = Expr();
    Skip();
    if (pos_ != text_.size()) {
      Fail(pos_, "unexpected '" + std::string(1, text_[pos_]) + "' after a complete expression");
    }
    return e;
  }

 private:
  [[noreturn]] void Fail(size_t at, const std::string& message) const {
    throw InputError(At(at), message);
  }

  // The scalar may span several lines: count newlines before `at`. Every name lookup asks for
  // its position, so the count resumes from the previous call (positions mostly increase):
  // restarting from 0 each time made a 1 MB sum of names quadratic (> 5 min; tests/hardening).
  SourcePosition At(size_t at) const {
    if (at < at_index_) {
      at_index_ = 0;
      at_line_ = where_.line;
      at_column_ = where_.column;
    }
    for (; at_index_ < at && at_index_ < text_.size(); ++at_index_) {
      if (text_[at_index_] == '\n') {
        ++at_line_;
        at_column_ = 0;
      } else {
        ++at_column_;
      }
    }
    SourcePosition p = where_;
    p.line = at_line_;
    p.column = at_column_ == 0 ? 1 : at_column_;
    return p;
  }

  void Skip() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }

  bool Accept(std::string_view token) {
    Skip();
    if (text_.substr(pos_, token.size()) == token) {
      pos_ += token.size();
      return true;
    }
    return false;
  }

  // Sums and products are built once from all their operands: `e += term` in a loop rebuilds
  // (and re-sorts) the whole sum at every step: quadratic, a 1 MB sum of 50 000 terms took 90 s
  // to parse (tests/hardening). GiNaC's canonical form is the same either way.
  GiNaC::ex Expr() {
    GiNaC::exvector terms{Term()};
    for (;;) {
      Skip();
      if (Accept("+")) {
        terms.push_back(Term());
      } else if (Accept("-")) {
        terms.push_back(-Term());
      } else {
        return terms.size() == 1 ? terms[0] : GiNaC::ex(GiNaC::add(terms));
      }
    }
  }

  GiNaC::ex Term() {
    GiNaC::exvector factors{Unary()};
    for (;;) {
      Skip();
      if (text_.substr(pos_, 2) == "**") break;  // handled by Power
      if (Accept("*")) {
        factors.push_back(Unary());
      } else if (pos_ < text_.size() && text_[pos_] == '/') {
        size_t at = ++pos_;
        GiNaC::ex d = Unary();
        if (d.is_zero()) Fail(at, "division by an expression that is identically zero");
        factors.push_back(GiNaC::pow(d, -1));
      } else {
        break;
      }
    }
    return factors.size() == 1 ? factors[0] : GiNaC::ex(GiNaC::mul(factors));
  }

  // Every recursion of the grammar passes through Unary (a '(' or an exponent starts one).
  GiNaC::ex Unary() {
    struct Depth {
      explicit Depth(int& d) : depth(++d) {}
      ~Depth() { --depth; }
      int& depth;
    } nested(depth_);
    if (depth_ > kMaxNesting) {
      Fail(pos_, "expression nested too deeply (more than " + std::to_string(kMaxNesting) +
                     " levels of parentheses, signs or exponents)");
    }
    if (Accept("-")) return -Unary();
    if (Accept("+")) return Unary();
    return Power();
  }

  // Refuses powers whose exact evaluation would be huge (see kMaxPowerBits).
  void CheckPowerSize(const GiNaC::ex& base, const GiNaC::ex& exponent, size_t at) const {
    if (!GiNaC::is_a<GiNaC::numeric>(exponent)) return;
    const GiNaC::numeric& k = GiNaC::ex_to<GiNaC::numeric>(exponent);
    if (!k.real().is_rational() || !k.imag().is_rational()) return;
    const GiNaC::numeric magnitude = GiNaC::abs(k.real()) + GiNaC::abs(k.imag());
    if (GiNaC::is_a<GiNaC::numeric>(base)) {
      const GiNaC::numeric& b = GiNaC::ex_to<GiNaC::numeric>(base);
      // 0^k, 1^k, (-1)^k, I^k: no growth.
      if (b.is_zero() || GiNaC::abs(b) == 1 || b == GiNaC::I || b == -GiNaC::I) return;
    } else if (magnitude > kMaxSymbolicExponent) {
      Fail(at, "exponent too large: at most " + std::to_string(kMaxSymbolicExponent) +
                   " in magnitude for a power of an expression");
    }
    if (magnitude * std::max<long>(1, MaxNumberBits(base)) > kMaxPowerBits) {
      Fail(at, "exponent too large: the exact value of this power would need more than " +
                   std::to_string(kMaxPowerBits) + " bits");
    }
  }

  GiNaC::ex Power() {
    GiNaC::ex base = Primary();
    Skip();
    if (Accept("**") || Accept("^")) {
      size_t at = pos_;
      GiNaC::ex exponent = Unary();
      if (base.is_zero() && GiNaC::is_a<GiNaC::numeric>(exponent)) {
        // Caught here, not from GiNaC's exception: GiNaC leaks the power when it throws.
        const GiNaC::numeric& k = GiNaC::ex_to<GiNaC::numeric>(exponent);
        if (k.real().is_negative()) Fail(at, "zero raised to a negative power");
        if (k.real().is_zero()) Fail(at, "zero raised to the power " + ToText(k) + " is undefined");
      }
      CheckPowerSize(base, exponent, at);
      GiNaC::ex power;
      try {
        power = GiNaC::pow(base, exponent);
      } catch (const std::exception& e) {  // GiNaC: 0^I, (0^(1/2))^(-1), ...
        Fail(at, std::string("this power is undefined (") + e.what() + ")");
      }
      // (a^j)^k evaluates to a^(j*k): keep the result within the same limit.
      if (GiNaC::is_a<GiNaC::power>(power) && !GiNaC::is_a<GiNaC::numeric>(power.op(0))) {
        CheckPowerSize(power.op(0), power.op(1), at);
      }
      return power;
    }
    return base;
  }

  GiNaC::ex Primary() {
    Skip();
    if (pos_ == text_.size()) Fail(pos_, "expected a number, a name or '(', found the end");
    char c = text_[pos_];
    if (c == '(') {
      size_t open = pos_++;
      GiNaC::ex e = Expr();
      Skip();
      if (!Accept(")")) Fail(pos_ < text_.size() ? pos_ : open, "expected ')' to close '(' ");
      return e;
    }
    if (IsDigit(c) || c == '.') {
      size_t len = ScanDecimal(text_.substr(pos_));
      if (len == 0) Fail(pos_, "malformed number");
      auto value = ParseExactDecimal(text_.substr(pos_, len));
      if (!value) Fail(pos_, "malformed number");
      pos_ += len;
      if (pos_ < text_.size() && IsNameStart(text_[pos_])) {
        Fail(pos_, "a name cannot follow a number directly (write '*' for a product)");
      }
      return *value;
    }
    if (IsNameStart(c)) {
      size_t start = pos_;
      while (pos_ < text_.size() && IsNameChar(text_[pos_])) ++pos_;
      std::string name(text_.substr(start, pos_ - start));
      Skip();
      if (pos_ < text_.size() && text_[pos_] == '(') return Call(name, start);
      if (auto value = lookup_(name, At(start))) return *value;
      if (name == "pi") return GiNaC::Pi;
      Fail(start, "undeclared name '" + name + "'");
    }
    Fail(pos_, "unexpected '" + std::string(1, c) + "'");
  }

  GiNaC::ex Call(const std::string& name, size_t start) {
    ++pos_;  // '('
    std::vector<GiNaC::ex> args;
    Skip();
    if (!Accept(")")) {
      for (;;) {
        args.push_back(Expr());
        Skip();
        if (Accept(")")) break;
        if (!Accept(",")) Fail(pos_, "expected ',' or ')' in the arguments of '" + name + "'");
      }
    }
    auto one = [&](auto fn) -> GiNaC::ex {
      if (args.size() != 1) {
        Fail(start, "'" + name + "' takes 1 argument, found " + std::to_string(args.size()));
      }
      try {
        return fn(args[0]);
      } catch (const std::exception& e) {  // GiNaC: log(0), tan(pi/2), atan(I), ...
        Fail(start, "'" + name + "' is undefined at this argument (" + e.what() + ")");
      }
    };
    if (name == "sin") return one([](const GiNaC::ex& a) { return GiNaC::sin(a); });
    if (name == "cos") return one([](const GiNaC::ex& a) { return GiNaC::cos(a); });
    if (name == "tan") return one([](const GiNaC::ex& a) { return GiNaC::tan(a); });
    if (name == "exp") return one([](const GiNaC::ex& a) { return GiNaC::exp(a); });
    if (name == "log") return one([](const GiNaC::ex& a) { return GiNaC::log(a); });
    if (name == "sqrt") return one([](const GiNaC::ex& a) { return GiNaC::sqrt(a); });
    if (name == "tanh") return one([](const GiNaC::ex& a) { return GiNaC::tanh(a); });
    if (name == "atan") return one([](const GiNaC::ex& a) { return GiNaC::atan(a); });
    if (name == "abs") return one([](const GiNaC::ex& a) { return GiNaC::abs(a); });
    Fail(start, "unknown function '" + name +
                    "' (known: sin, cos, tan, exp, log, sqrt, tanh, atan, abs)");
  }

  static std::string ToText(const GiNaC::ex& e) {
    std::ostringstream out;
    out << e;
    return out.str();
  }

  std::string_view text_;
  SourcePosition where_;
  const SymbolLookup& lookup_;
  size_t pos_ = 0;
  int depth_ = 0;
  // At()'s resumable count: the position of text_[at_index_].
  mutable size_t at_index_ = 0;
  mutable int at_line_ = where_.line;
  mutable int at_column_ = where_.column;
};

}  // namespace

std::optional<GiNaC::numeric> ParseExactDecimal(std::string_view text) {
  size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  std::string_view body = text.substr(i);
  size_t len = ScanDecimal(body);
  if (len == 0 || len != body.size()) return std::nullopt;
  std::string digits;
  long exponent = 0;
  size_t k = 0;
  for (; k < body.size() && body[k] != 'e' && body[k] != 'E'; ++k) {
    if (body[k] == '.') continue;
    digits += body[k];
  }
  size_t dot = body.find('.');
  size_t mantissa_end = k;
  if (dot != std::string_view::npos && dot < mantissa_end) {
    exponent -= static_cast<long>(mantissa_end - dot - 1);
  }
  if (k < body.size()) {
    std::string_view e = body.substr(k + 1);
    bool e_negative = false;
    size_t j = 0;
    if (j < e.size() && (e[j] == '+' || e[j] == '-')) e_negative = e[j++] == '-';
    long value = 0;
    for (; j < e.size(); ++j) {
      value = value * 10 + (e[j] - '0');
      // Exponents this large have no physical meaning and would make huge exact integers.
      if (value > 4000) return std::nullopt;
    }
    exponent += e_negative ? -value : value;
  }
  size_t first = digits.find_first_not_of('0');
  GiNaC::numeric mantissa =
      first == std::string::npos ? GiNaC::numeric(0) : GiNaC::numeric(digits.substr(first).c_str());
  GiNaC::numeric scale = GiNaC::pow(GiNaC::numeric(10), GiNaC::numeric(exponent < 0 ? -exponent : exponent));
  GiNaC::numeric value = exponent < 0 ? mantissa / scale : mantissa * scale;
  return negative ? -value : value;
}

GiNaC::ex ParseExpression(std::string_view text, const SourcePosition& where,
                          const SymbolLookup& lookup) {
  return Parser(text, where, lookup).Parse();
}

}  // namespace stabilis::model
