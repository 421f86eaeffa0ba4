#include "stabilis/model/plant_model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace stabilis::model {
namespace {

ExprMatrix Jacobian(const std::vector<GiNaC::ex>& f, const std::vector<GiNaC::symbol>& z) {
  ExprMatrix J(static_cast<int>(f.size()), static_cast<int>(z.size()));
  for (int i = 0; i < J.rows; ++i) {
    for (int j = 0; j < J.cols; ++j) J(i, j) = GiNaC::normal(f[i].diff(z[j]));
  }
  return J;
}

ExprMatrix Map(const ExprMatrix& M, const GiNaC::exmap& values) {
  ExprMatrix out(M.rows, M.cols);
  for (size_t k = 0; k < M.entries.size(); ++k) out.entries[k] = M.entries[k].subs(values);
  return out;
}

// The plain text of an expression in the same form in every process. GiNaC prints sums and
// products in its internal order, which follows hashes seeded by type-information addresses (so it
// changes with the address-space layout), and it may keep a sum inside a product with either sign
// (4000·(5u1 − 17x) or −4000·(17x − 5u1)). Here operands are sorted by their own (sign-free) text,
// a sum inside a product carries the sign of its first term outwards, and the syntax is GiNaC's
// (x^(-1), sqrt(x), no spaces), so reports and `stabilis check` read the same from run to run.
class StablePrinter {
 public:
  std::string Print(const GiNaC::ex& e) {
    if (GiNaC::is_a<GiNaC::add>(e)) return Sum(e);
    bool negative = false;
    const std::string text = Unsigned(e, &negative);
    return negative ? "-" + text : text;
  }

 private:
  static std::string Atom(const GiNaC::ex& e) {
    std::ostringstream out;
    out << e;
    return out.str();
  }

  // The terms of a sum, each as (negative, text of its magnitude), in the order of the text of their
  // symbols (the coefficient left out, so that x^2, x*y, y^2 read in that order), a number last.
  std::vector<std::pair<bool, std::string>> Terms(const GiNaC::ex& e) {
    struct Term {
      std::string key;
      bool negative = false;
      std::string text;
    };
    std::vector<Term> terms;
    for (std::size_t i = 0; i < e.nops(); ++i) {
      Term t;
      if (GiNaC::is_a<GiNaC::mul>(e.op(i))) {
        const Product p = ProductOf(e.op(i));
        t.negative = p.negative;
        t.text = p.Text();
        t.key = p.factors;
      } else {
        t.text = Unsigned(e.op(i), &t.negative);
        t.key = GiNaC::is_a<GiNaC::numeric>(e.op(i)) ? "~" : t.text;  // "~": after every name
      }
      terms.push_back(std::move(t));
    }
    std::sort(terms.begin(), terms.end(),
              [](const Term& l, const Term& r) { return l.key != r.key ? l.key < r.key : l.text < r.text; });
    std::vector<std::pair<bool, std::string>> out;
    for (Term& t : terms) out.emplace_back(t.negative, std::move(t.text));
    return out;
  }

  static std::string Join(const std::vector<std::pair<bool, std::string>>& terms, bool flip) {
    std::string out;
    for (std::size_t i = 0; i < terms.size(); ++i) {
      const bool minus = terms[i].first != flip;
      if (i == 0) out += minus ? "-" : "";
      else out += minus ? "-" : "+";
      out += terms[i].second;
    }
    return out;
  }

  std::string Sum(const GiNaC::ex& e) { return Join(Terms(e), false); }

  // A factor's text, parenthesised where GiNaC would; *negative gets the sign a sum inside it gave
  // up (a sum, or a sum to an odd integer power).
  std::string Factor(const GiNaC::ex& e, bool* negative) {
    if (GiNaC::is_a<GiNaC::add>(e)) {
      const auto terms = Terms(e);
      *negative = terms.front().first;
      return "(" + Join(terms, *negative) + ")";
    }
    return Unsigned(e, negative);
  }

  // A product's magnitude: its coefficient's text ("1" omitted) and its other factors' texts in
  // their order, with the sign they all give up.
  struct Product {
    std::string coefficient, factors;
    bool negative = false;
    std::string Text() const {
      if (coefficient.empty() || coefficient == "1") return factors;
      return factors.empty() ? coefficient : coefficient + "*" + factors;
    }
  };
  Product ProductOf(const GiNaC::ex& e) {
    Product p;
    std::vector<std::string> factors;
    for (std::size_t i = 0; i < e.nops(); ++i) {
      bool flipped = false;
      if (GiNaC::is_a<GiNaC::numeric>(e.op(i))) {
        p.coefficient = Unsigned(e.op(i), &flipped);
      } else {
        factors.push_back(Factor(e.op(i), &flipped));
      }
      p.negative = p.negative != flipped;
    }
    std::sort(factors.begin(), factors.end());
    for (const std::string& f : factors) p.factors += (p.factors.empty() ? "" : "*") + f;
    return p;
  }

  // e's magnitude as text, its sign in *negative (false unless e is a negative number, a product
  // with a negative coefficient, or a sign given up by a sum inside it).
  std::string Unsigned(const GiNaC::ex& e, bool* negative) {
    *negative = false;
    if (GiNaC::is_a<GiNaC::numeric>(e)) {
      const GiNaC::numeric& v = GiNaC::ex_to<GiNaC::numeric>(e);
      if (v.is_real() && v.is_negative()) {
        *negative = true;
        return Atom(-v);
      }
      return Atom(e);
    }
    if (GiNaC::is_a<GiNaC::add>(e)) return "(" + Sum(e) + ")";
    if (GiNaC::is_a<GiNaC::mul>(e)) {
      const Product p = ProductOf(e);
      *negative = p.negative;
      return p.Text();
    }
    if (GiNaC::is_a<GiNaC::power>(e)) {
      const GiNaC::ex base = e.op(0), exponent = e.op(1);
      const bool integer = exponent.info(GiNaC::info_flags::integer);
      std::string base_text;
      if (integer) {  // an odd power keeps the sign a sum base gives up; Factor wraps a sum
        bool base_negative = false;
        base_text = Factor(base, &base_negative);
        *negative = base_negative && exponent.info(GiNaC::info_flags::odd);
      } else {
        base_text = Print(base);
        if (exponent.is_equal(GiNaC::numeric(1, 2))) return "sqrt(" + base_text + ")";
      }
      const bool atom = GiNaC::is_a<GiNaC::symbol>(base) || GiNaC::is_a<GiNaC::function>(base) ||
                        GiNaC::is_a<GiNaC::constant>(base) ||
                        (GiNaC::is_a<GiNaC::numeric>(base) && GiNaC::ex_to<GiNaC::numeric>(base).is_pos_integer());
      const bool wrapped_by_factor = integer && GiNaC::is_a<GiNaC::add>(base);
      if (!atom && !wrapped_by_factor) base_text = "(" + base_text + ")";
      const bool plain = exponent.info(GiNaC::info_flags::posint);
      return base_text + "^" + (plain ? Atom(exponent) : "(" + Atom(exponent) + ")");
    }
    if (GiNaC::is_a<GiNaC::function>(e)) {
      const std::string name = GiNaC::ex_to<GiNaC::function>(e).get_name();
      // f(−a) = −f(a) for an odd f: the argument's sign goes outwards, as a sum's inside a product;
      // f(−a) = f(a) for an even f: it is dropped.
      static const char* const kOdd[] = {"sin", "tan", "sinh", "tanh", "asin", "atan", "asinh", "atanh"};
      static const char* const kEven[] = {"cos", "cosh", "abs"};
      const bool odd = std::find(std::begin(kOdd), std::end(kOdd), name) != std::end(kOdd);
      const bool even = std::find(std::begin(kEven), std::end(kEven), name) != std::end(kEven);
      if (e.nops() == 1 && (odd || even)) {
        bool argument_negative = false;
        std::string argument = Factor(e.op(0), &argument_negative);
        if (GiNaC::is_a<GiNaC::add>(e.op(0))) argument = argument.substr(1, argument.size() - 2);  // Factor's parentheses
        *negative = odd && argument_negative;
        return name + "(" + argument + ")";
      }
      std::string out = name + "(";
      for (std::size_t i = 0; i < e.nops(); ++i) out += (i ? "," : "") + Print(e.op(i));
      return out + ")";
    }
    return Atom(e);  // symbols, constants
  }
};

}  // namespace

GiNaC::numeric ExactRational(double value) {
  if (!std::isfinite(value)) throw std::domain_error("ExactRational: value is not finite");
  if (value == 0) return 0;
  int exponent = 0;
  const double fraction = std::frexp(value, &exponent);  // value = fraction · 2^exponent
  const auto mantissa = static_cast<long long>(std::ldexp(fraction, 53));  // exact
  exponent -= 53;
  GiNaC::numeric result(static_cast<long>(mantissa));
  GiNaC::numeric two_power = GiNaC::pow(GiNaC::numeric(2), GiNaC::numeric(std::abs(exponent)));
  return exponent >= 0 ? result * two_power : result / two_power;
}

double ToDouble(const GiNaC::ex& value) {
  GiNaC::ex v = value;
  if (!GiNaC::is_a<GiNaC::numeric>(v)) v = GiNaC::evalf(v);
  if (!GiNaC::is_a<GiNaC::numeric>(v)) {
    std::ostringstream text;
    text << value;
    throw std::domain_error("ToDouble: '" + text.str() + "' is not a number");
  }
  const GiNaC::numeric& n = GiNaC::ex_to<GiNaC::numeric>(v);
  if (!n.is_real()) throw std::domain_error("ToDouble: complex value");
  // CLN rounds rationals correctly to the nearest double.
  return n.to_double();
}

PlantModel::PlantModel(const PlantSpec& spec) {
  for (const auto& v : spec.states) {
    x_.push_back(v.symbol);
    state_names_.push_back(v.name);
  }
  for (const auto& v : spec.inputs) {
    u_.push_back(v.symbol);
    input_names_.push_back(v.name);
  }
  const GiNaC::exmap params = spec.ParameterValues();
  f_sym_ = spec.dynamics;
  h_sym_ = spec.outputs;
  for (const auto& e : f_sym_) f_.push_back(e.subs(params));
  for (const auto& e : h_sym_) h_.push_back(e.subs(params));
  dfdx_sym_ = Jacobian(f_sym_, x_);
  dfdu_sym_ = Jacobian(f_sym_, u_);
  dhdx_sym_ = Jacobian(h_sym_, x_);
  dfdx_ = Map(dfdx_sym_, params);
  dfdu_ = Map(dfdu_sym_, params);
  dhdx_ = Map(dhdx_sym_, params);
}

GiNaC::exmap PlantModel::PointMap(const std::vector<GiNaC::ex>& x_star,
                                  const std::vector<GiNaC::ex>& u_star) const {
  GiNaC::exmap at;
  for (size_t i = 0; i < x_.size(); ++i) at[x_[i]] = x_star.at(i);
  for (size_t j = 0; j < u_.size(); ++j) at[u_[j]] = u_star.at(j);
  return at;
}

ExprMatrix PlantModel::Substitute(const ExprMatrix& M, const GiNaC::exmap& at) {
  return Map(M, at);
}

Eigen::MatrixXd PlantModel::ToDouble(const ExprMatrix& M) {
  Eigen::MatrixXd out(M.rows, M.cols);
  for (int i = 0; i < M.rows; ++i) {
    for (int j = 0; j < M.cols; ++j) out(i, j) = model::ToDouble(M(i, j));
  }
  return out;
}

Eigen::VectorXd PlantModel::ToDouble(const std::vector<GiNaC::ex>& v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) out(static_cast<Eigen::Index>(i)) = model::ToDouble(v[i]);
  return out;
}

bool PlantModel::IsRational(const ExprMatrix& M) {
  for (const auto& e : M.entries) {
    if (!GiNaC::is_a<GiNaC::numeric>(e) || !GiNaC::ex_to<GiNaC::numeric>(e).is_rational()) {
      return false;
    }
  }
  return true;
}

std::string PlantModel::ToText(const GiNaC::ex& e, TextFormat format) {
  if (format == TextFormat::kPlain) return StablePrinter().Print(e);
  std::ostringstream out;  // LaTeX: GiNaC's own order (which may change from run to run)
  out << GiNaC::latex << e;
  return out.str();
}

}  // namespace stabilis::model
