#include "stabilis/certify/interval_eval.hpp"

#include <map>
#include <sstream>

#include "stabilis/model/error.hpp"
#include "stabilis/model/internal/stable_order.hpp"

namespace stabilis::certify {

bool IsBounded(const Interval& x) {
  return std::isfinite(x.lower()) && std::isfinite(x.upper()) && x.lower() <= x.upper();
}

double Magnitude(const Interval& x) {
  if (!IsBounded(x)) return std::numeric_limits<double>::infinity();
  return std::max(std::abs(x.lower()), std::abs(x.upper()));
}

namespace {

[[noreturn]] void Unsupported(const std::string& what, const GiNaC::ex& e) {
  std::ostringstream text;
  text << "ExpressionProgram::Compile: " << what << " in '" << e << "'";
  throw InputError({}, text.str());
}

// Enclosure of a real GiNaC number. Integers of magnitude ≤ 2^53 are exact doubles; other
// numbers are converted (error ≤ 1 ulp) and widened by two ulps each way.
Interval EncloseNumber(const GiNaC::numeric& n, const GiNaC::ex& context) {
  if (!n.is_real()) Unsupported("complex number " + std::to_string(n.real().to_double()), context);
  const double d = n.to_double();
  if (n.is_integer() && std::abs(d) <= 9007199254740992.0) return Interval(d, d);
  return Interval(OutwardRounding::Down(d, 2), OutwardRounding::Up(d, 2));
}

bool FitsInt(const GiNaC::numeric& n) {
  return n.is_integer() && GiNaC::abs(n) <= GiNaC::numeric(1 << 30);
}

// ---- the scalar kernels, overloaded for double and Interval --------------------------------

double PowInt(double x, int k) { return std::pow(x, k); }
Interval PowInt(const Interval& x, int k) {
  if (k < 0 && boost::numeric::zero_in(x)) return Interval::whole();
  return boost::numeric::pow(x, k);
}

// x^(p/q) with q ≥ 2: real odd roots of negative numbers, NaN for even roots of negatives.
double PowRational(double x, int p, int q) {
  double root;
  if (x < 0.0) {
    if (q % 2 == 0) return std::numeric_limits<double>::quiet_NaN();
    root = -std::pow(-x, 1.0 / q);
  } else {
    root = std::pow(x, 1.0 / q);
  }
  return std::pow(root, p);
}
Interval PowRational(const Interval& x, int p, int q) {
  if (q % 2 == 0 && x.lower() < 0.0) return Interval::whole();  // leaves the domain
  if (q == 2 && p == 1) return boost::numeric::sqrt(x);
  const Interval root = boost::numeric::nth_root(x, q);
  return PowInt(root, p);
}

double PowReal(double x, double r) { return std::pow(x, r); }
Interval PowReal(const Interval& x, double r) {
  if (x.lower() > 0.0) return boost::numeric::exp(Interval(r, r) * boost::numeric::log(x));
  if (x.lower() == 0.0 && r > 0.0) {
    if (x.upper() == 0.0) return Interval(0.0, 0.0);
    const Interval top = boost::numeric::exp(Interval(r, r) * boost::numeric::log(Interval(x.upper())));
    return Interval(0.0, top.upper());
  }
  return Interval::whole();
}

double PowGeneral(double b, double e) { return std::pow(b, e); }
Interval PowGeneral(const Interval& b, const Interval& e) {
  if (!(b.lower() > 0.0)) return Interval::whole();
  return boost::numeric::exp(e * boost::numeric::log(b));
}

double Log(double x) { return std::log(x); }
Interval Log(const Interval& x) {
  if (!(x.lower() > 0.0)) return Interval::whole();
  return boost::numeric::log(x);
}

double Sin(double x) { return std::sin(x); }
Interval Sin(const Interval& x) { return IsBounded(x) ? boost::numeric::sin(x) : Interval(-1.0, 1.0); }
double Cos(double x) { return std::cos(x); }
Interval Cos(const Interval& x) { return IsBounded(x) ? boost::numeric::cos(x) : Interval(-1.0, 1.0); }
double Tan(double x) { return std::tan(x); }
Interval Tan(const Interval& x) { return IsBounded(x) ? boost::numeric::tan(x) : Interval::whole(); }
double Exp(double x) { return std::exp(x); }
Interval Exp(const Interval& x) { return boost::numeric::exp(x); }
double Tanh(double x) { return std::tanh(x); }
Interval Tanh(const Interval& x) { return boost::numeric::tanh(x); }
double Sinh(double x) { return std::sinh(x); }
Interval Sinh(const Interval& x) { return boost::numeric::sinh(x); }
double Cosh(double x) { return std::cosh(x); }
Interval Cosh(const Interval& x) { return boost::numeric::cosh(x); }
double Atan(double x) { return std::atan(x); }
Interval Atan(const Interval& x) { return boost::numeric::atan(x); }
double Abs(double x) { return std::abs(x); }
Interval Abs(const Interval& x) { return boost::numeric::abs(x); }

template <class T>
T Constant(double value, const Interval& enclosure);
template <>
double Constant<double>(double value, const Interval&) { return value; }
template <>
Interval Constant<Interval>(double, const Interval& enclosure) { return enclosure; }

}  // namespace

// Builds the node list of an ExpressionProgram by a memoised post-order walk of the GiNaC tree.
class ExpressionCompiler {
 public:
  ExpressionCompiler(ExpressionProgram& program, const std::vector<GiNaC::symbol>& inputs)
      : program_(program) {
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      ExpressionProgram::Node node;
      node.op = ExpressionProgram::Op::kInput;
      node.index = static_cast<int>(k);
      const int id = Push(node, {});
      if (!memo_.emplace(inputs[k], id).second) {
        Unsupported("input symbol listed twice", inputs[k]);
      }
    }
  }

  // The node of e, with every sign the expression's form leaves to GiNaC taken out (see Signed).
  int Visit(const GiNaC::ex& e) { return Materialise(VisitSigned(e)); }

 private:
  // A node and a sign: the expression is −node when `negative`. GiNaC writes a sum inside a
  // product, or under an odd power or function, with either sign, by its process-dependent term
  // order (−3·D⁻¹·(a − b) in one run, 3·D⁻¹·(b − a) in another). The program is built from
  // sign-free nodes: numbers by magnitude, a sum's sign fixed by its first term in StableOrder,
  // and a product's, an odd power's and an odd function's sign passed outwards, so that both
  // forms give the same nodes, and every enclosure the same digits, in every process.
  struct Signed {
    int id = -1;
    bool negative = false;
  };

  Signed VisitSigned(const GiNaC::ex& e) {
    if (auto it = signed_memo_.find(e); it != signed_memo_.end()) return it->second;
    const Signed result = BuildSigned(e);
    signed_memo_.emplace(e, result);
    return result;
  }

  int Negated(int id) {
    using Op = ExpressionProgram::Op;
    if (auto it = negated_.find(id); it != negated_.end()) return it->second;
    const int minus_one = Plain(GiNaC::ex(-1));
    ExpressionProgram::Node node;
    node.op = Op::kMul;
    const int negated = Push(node, {minus_one, id});
    negated_.emplace(id, negated);
    return negated;
  }

  int Materialise(const Signed& s) { return s.negative ? Negated(s.id) : s.id; }

  Signed BuildSigned(const GiNaC::ex& e) {
    using Op = ExpressionProgram::Op;
    if (GiNaC::is_a<GiNaC::numeric>(e) && GiNaC::ex_to<GiNaC::numeric>(e).is_real()) {
      const GiNaC::numeric& n = GiNaC::ex_to<GiNaC::numeric>(e);
      return {Plain(GiNaC::ex(GiNaC::abs(n))), n.is_negative()};
    }
    if (GiNaC::is_a<GiNaC::add>(e)) {
      std::vector<Signed> terms;
      for (const GiNaC::ex& operand : order_.SortedOperands(e)) terms.push_back(VisitSigned(operand));
      const bool flip = terms.front().negative;
      std::vector<int> args;
      for (const Signed& t : terms) args.push_back(t.negative != flip ? Negated(t.id) : t.id);
      ExpressionProgram::Node node;
      node.op = Op::kAdd;
      return {Push(node, args), flip};
    }
    if (GiNaC::is_a<GiNaC::mul>(e)) {
      bool negative = false;
      std::vector<int> args;
      for (const GiNaC::ex& operand : order_.SortedOperands(e)) {
        const Signed factor = VisitSigned(operand);
        negative = negative != factor.negative;
        const ExpressionProgram::Node& n = program_.nodes_[static_cast<std::size_t>(factor.id)];
        if (n.op == Op::kConst && n.value == 1.0 && n.enclosure.lower() == 1.0 && n.enclosure.upper() == 1.0) {
          continue;  // a product's ±1
        }
        args.push_back(factor.id);
      }
      if (args.empty()) return {Plain(GiNaC::ex(1)), negative};
      if (args.size() == 1) return {args[0], negative};
      ExpressionProgram::Node node;
      node.op = Op::kMul;
      return {Push(node, args), negative};
    }
    if (GiNaC::is_a<GiNaC::power>(e) && GiNaC::is_a<GiNaC::numeric>(e.op(1)) &&
        FitsInt(GiNaC::ex_to<GiNaC::numeric>(e.op(1)))) {
      const Signed base = VisitSigned(e.op(0));
      ExpressionProgram::Node node;
      node.op = Op::kPowInt;
      node.index = GiNaC::ex_to<GiNaC::numeric>(e.op(1)).to_int();
      return {Push(node, {base.id}), base.negative && node.index % 2 != 0};
    }
    if (GiNaC::is_a<GiNaC::function>(e) && e.nops() == 1) {
      const std::string name = GiNaC::ex_to<GiNaC::function>(e).get_name();
      static const std::map<std::string, std::pair<Op, bool>> kSymmetric = {
          {"sin", {Op::kSin, true}},   {"tan", {Op::kTan, true}},   {"tanh", {Op::kTanh, true}},
          {"sinh", {Op::kSinh, true}}, {"atan", {Op::kAtan, true}}, {"cos", {Op::kCos, false}},
          {"cosh", {Op::kCosh, false}}, {"abs", {Op::kAbs, false}}};
      if (auto it = kSymmetric.find(name); it != kSymmetric.end()) {
        const Signed argument = VisitSigned(e.op(0));
        ExpressionProgram::Node node;
        node.op = it->second.first;
        return {Push(node, {argument.id}), it->second.second && argument.negative};
      }
    }
    return {Plain(e), false};
  }

  // The node of e as GiNaC writes it (numbers, inputs, constants, the other powers and functions).
  int Plain(const GiNaC::ex& e) {
    using Op = ExpressionProgram::Op;
    auto found = memo_.find(e);
    if (found != memo_.end()) return found->second;
    ExpressionProgram::Node node;
    std::vector<int> args;
    if (GiNaC::is_a<GiNaC::numeric>(e)) {
      const auto& n = GiNaC::ex_to<GiNaC::numeric>(e);
      node.op = Op::kConst;
      node.enclosure = EncloseNumber(n, e);
      node.value = n.to_double();
    } else if (GiNaC::is_a<GiNaC::constant>(e)) {
      const GiNaC::ex v = e.evalf();
      if (!GiNaC::is_a<GiNaC::numeric>(v)) Unsupported("constant without a value", e);
      const double d = GiNaC::ex_to<GiNaC::numeric>(v).to_double();
      node.op = Op::kConst;
      node.value = d;
      node.enclosure = Interval(OutwardRounding::Down(d, 2), OutwardRounding::Up(d, 2));
    } else if (GiNaC::is_a<GiNaC::symbol>(e)) {
      Unsupported("symbol that is not an input", e);
    } else if (GiNaC::is_a<GiNaC::power>(e)) {
      const GiNaC::ex base = e.op(0);
      const GiNaC::ex expo = e.op(1);
      args.push_back(Visit(base));
      if (GiNaC::is_a<GiNaC::numeric>(expo) && GiNaC::ex_to<GiNaC::numeric>(expo).is_real()) {
        const auto& r = GiNaC::ex_to<GiNaC::numeric>(expo);
        if (FitsInt(r)) {
          node.op = Op::kPowInt;
          node.index = r.to_int();
        } else if (r.is_rational() && FitsInt(r.numer()) && FitsInt(r.denom())) {
          node.op = Op::kPowRational;
          node.index = r.numer().to_int();
          node.denom = r.denom().to_int();
        } else {
          node.op = Op::kPowReal;
          node.value = r.to_double();
        }
      } else {
        node.op = Op::kPowGeneral;
        args.push_back(Visit(expo));
      }
    } else if (GiNaC::is_a<GiNaC::function>(e)) {
      const std::string name = GiNaC::ex_to<GiNaC::function>(e).get_name();
      static const std::map<std::string, Op> kFunctions = {
          {"sin", Op::kSin},   {"cos", Op::kCos},   {"tan", Op::kTan},   {"exp", Op::kExp},
          {"log", Op::kLog},   {"tanh", Op::kTanh}, {"sinh", Op::kSinh}, {"cosh", Op::kCosh},
          {"atan", Op::kAtan}, {"abs", Op::kAbs}};
      auto it = kFunctions.find(name);
      if (it == kFunctions.end() || e.nops() != 1) Unsupported("unsupported function '" + name + "'", e);
      node.op = it->second;
      args.push_back(Visit(e.op(0)));
    } else {
      Unsupported("unsupported expression type", e);
    }
    const int id = Push(node, args);
    memo_.emplace(e, id);
    return id;
  }

  int Push(ExpressionProgram::Node node, const std::vector<int>& args) {
    node.first = static_cast<int>(program_.operands_.size());
    node.count = static_cast<int>(args.size());
    program_.operands_.insert(program_.operands_.end(), args.begin(), args.end());
    program_.nodes_.push_back(node);
    return static_cast<int>(program_.nodes_.size()) - 1;
  }

  ExpressionProgram& program_;
  std::map<GiNaC::ex, int, GiNaC::ex_is_less> memo_;
  std::map<GiNaC::ex, Signed, GiNaC::ex_is_less> signed_memo_;
  std::map<int, int> negated_;
  model::internal::StableOrder order_;
};

ExpressionProgram ExpressionProgram::Compile(const std::vector<GiNaC::ex>& outputs,
                                             const std::vector<GiNaC::symbol>& inputs) {
  ExpressionProgram program;
  program.num_inputs_ = static_cast<int>(inputs.size());
  ExpressionCompiler compiler(program, inputs);
  for (const GiNaC::ex& f : outputs) program.outputs_.push_back(compiler.Visit(f.eval()));
  return program;
}

template <class T>
void ExpressionProgram::Run(std::span<const T> in, std::vector<T>& work) const {
  work.resize(nodes_.size());
  for (std::size_t id = 0; id < nodes_.size(); ++id) {
    const Node& node = nodes_[id];
    const int* arg = operands_.data() + node.first;
    T& v = work[id];
    switch (node.op) {
      case Op::kInput: v = in[static_cast<std::size_t>(node.index)]; break;
      case Op::kConst: v = Constant<T>(node.value, node.enclosure); break;
      case Op::kAdd: {
        v = work[static_cast<std::size_t>(arg[0])];
        for (int k = 1; k < node.count; ++k) v = v + work[static_cast<std::size_t>(arg[k])];
        break;
      }
      case Op::kMul: {
        v = work[static_cast<std::size_t>(arg[0])];
        for (int k = 1; k < node.count; ++k) v = v * work[static_cast<std::size_t>(arg[k])];
        break;
      }
      case Op::kPowInt: v = PowInt(work[static_cast<std::size_t>(arg[0])], node.index); break;
      case Op::kPowRational:
        v = PowRational(work[static_cast<std::size_t>(arg[0])], node.index, node.denom);
        break;
      case Op::kPowReal: v = PowReal(work[static_cast<std::size_t>(arg[0])], node.value); break;
      case Op::kPowGeneral:
        v = PowGeneral(work[static_cast<std::size_t>(arg[0])], work[static_cast<std::size_t>(arg[1])]);
        break;
      case Op::kSin: v = Sin(work[static_cast<std::size_t>(arg[0])]); break;
      case Op::kCos: v = Cos(work[static_cast<std::size_t>(arg[0])]); break;
      case Op::kTan: v = Tan(work[static_cast<std::size_t>(arg[0])]); break;
      case Op::kExp: v = Exp(work[static_cast<std::size_t>(arg[0])]); break;
      case Op::kLog: v = Log(work[static_cast<std::size_t>(arg[0])]); break;
      case Op::kTanh: v = Tanh(work[static_cast<std::size_t>(arg[0])]); break;
      case Op::kSinh: v = Sinh(work[static_cast<std::size_t>(arg[0])]); break;
      case Op::kCosh: v = Cosh(work[static_cast<std::size_t>(arg[0])]); break;
      case Op::kAtan: v = Atan(work[static_cast<std::size_t>(arg[0])]); break;
      case Op::kAbs: v = Abs(work[static_cast<std::size_t>(arg[0])]); break;
    }
  }
}

void ExpressionProgram::Evaluate(std::span<const double> in, std::span<double> out) const {
  thread_local std::vector<double> work;
  Run<double>(in, work);
  for (std::size_t k = 0; k < outputs_.size(); ++k) out[k] = work[static_cast<std::size_t>(outputs_[k])];
}

void ExpressionProgram::Evaluate(std::span<const Interval> in, std::span<Interval> out) const {
  std::vector<Interval> work;
  Run<Interval>(in, work);
  for (std::size_t k = 0; k < outputs_.size(); ++k) out[k] = work[static_cast<std::size_t>(outputs_[k])];
}

Interval EncloseOverBox(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& x,
                        const std::vector<Interval>& box) {
  if (box.size() != x.size()) {
    throw PreconditionError("EncloseOverBox: box has " + std::to_string(box.size()) +
                             " intervals but there are " + std::to_string(x.size()) + " symbols");
  }
  const ExpressionProgram program = ExpressionProgram::Compile({e}, x);
  Interval out[1] = {Interval(0.0)};
  program.Evaluate(std::span<const Interval>(box), std::span<Interval>(out, 1));
  return out[0];
}

}  // namespace stabilis::certify
