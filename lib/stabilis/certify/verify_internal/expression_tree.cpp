#include "stabilis/certify/verify_internal/expression_tree.hpp"

#include <algorithm>
#include <sstream>

#include "stabilis/model/error.hpp"

namespace stabilis::certify::verify::internal {
namespace {

using Node = ExpressionTree::Node;

std::string ExpressionText(const GiNaC::ex& e) {
  std::ostringstream text;
  text << e;
  return text.str();
}

[[noreturn]] void FailToCompile(const std::string& what) { throw InputError({}, "verifier: " + what); }

// GiNaC prints a rational as "p/q" or "p"; both are read back exactly.
Rational ToRational(const GiNaC::numeric& q) {
  if (!q.is_rational()) FailToCompile("the number " + ExpressionText(q) + " is not an exact rational");
  Rational r;
  if (!Rational::FromString(ExpressionText(q), &r)) FailToCompile("cannot read the number " + ExpressionText(q));
  return r;
}

char FunctionCode(const std::string& name) {
  if (name == "sin") return 's';
  if (name == "cos") return 'c';
  if (name == "tan") return 't';
  if (name == "exp") return 'e';
  if (name == "log") return 'l';
  if (name == "tanh") return 'h';
  if (name == "atan") return 'a';
  if (name == "abs") return '|';
  return 0;
}

class Compiler {
 public:
  Compiler(const std::vector<GiNaC::symbol>& variables,
           const std::map<GiNaC::ex, GiNaC::ex, GiNaC::ex_is_less>& parameters, std::vector<Node>* nodes)
      : parameters_(parameters), nodes_(nodes) {
    for (std::size_t k = 0; k < variables.size(); ++k) variables_[variables[k]] = static_cast<int>(k);
  }

  // The node of e, with every sign the expression's form leaves to GiNaC taken out (see Signed).
  int Visit(const GiNaC::ex& e) { return Materialise(VisitSigned(e)); }

 private:
  int Push(Node node) {
    nodes_->push_back(std::move(node));
    return static_cast<int>(nodes_->size()) - 1;
  }

  int Constant(const Rational& q) {
    Node node;
    node.op = Node::Op::kConstant;
    node.number = q;
    return Push(std::move(node));
  }

  // A node and a sign: the expression is −node when `negative`. GiNaC writes a sum inside a
  // product, or under an odd power or function, with either sign, by its process-dependent term
  // order (−3·D⁻¹·(a − b) in one run, 3·D⁻¹·(b − a) in another). The tree is built from
  // sign-free nodes: numbers by magnitude, a sum's sign fixed by its first term in Key order, and
  // a product's, an odd power's and an odd function's sign passed outwards, so that both forms
  // give the same nodes, and every enclosure the same digits, in every process.
  struct Signed {
    int index = -1;
    bool negative = false;
  };

  Signed VisitSigned(const GiNaC::ex& e) {
    if (auto it = seen_.find(e); it != seen_.end()) return it->second;
    const Signed result = BuildSigned(e);
    seen_[e] = result;
    return result;
  }

  int Negated(int index) {
    if (auto it = negated_.find(index); it != negated_.end()) return it->second;
    if (minus_one_ < 0) minus_one_ = Constant(Rational(-1));
    Node node;
    node.op = Node::Op::kMul;
    node.args = {minus_one_, index};
    const int negated = Push(std::move(node));
    negated_[index] = negated;
    return negated;
  }

  int Materialise(const Signed& s) { return s.negative ? Negated(s.index) : s.index; }

  std::vector<GiNaC::ex> SortedOperands(const GiNaC::ex& e) {
    std::vector<GiNaC::ex> operands;
    for (std::size_t i = 0; i < e.nops(); ++i) operands.push_back(e.op(i));
    std::stable_sort(operands.begin(), operands.end(),
                     [&](const GiNaC::ex& a, const GiNaC::ex& b) { return Key(a) < Key(b); });
    return operands;
  }

  Signed BuildSigned(const GiNaC::ex& e) {
    if (GiNaC::is_a<GiNaC::numeric>(e)) {
      const Rational q = ToRational(GiNaC::ex_to<GiNaC::numeric>(e));
      return {Constant(Abs(q)), q.Sign() < 0};
    }
    if (GiNaC::is_a<GiNaC::symbol>(e)) {
      if (auto it = parameters_.find(e); it != parameters_.end()) {
        if (++depth_ > 1000) FailToCompile("parameters are nested more than 1000 deep");
        const Signed value = VisitSigned(it->second);
        --depth_;
        return value;
      }
    }
    if (GiNaC::is_a<GiNaC::add>(e)) {
      std::vector<Signed> terms;
      for (const GiNaC::ex& operand : SortedOperands(e)) terms.push_back(VisitSigned(operand));
      const bool flip = terms.front().negative;
      Node node;
      node.op = Node::Op::kAdd;
      for (const Signed& t : terms) node.args.push_back(t.negative != flip ? Negated(t.index) : t.index);
      return {Push(std::move(node)), flip};
    }
    if (GiNaC::is_a<GiNaC::mul>(e)) {
      Node node;
      node.op = Node::Op::kMul;
      bool negative = false;
      for (const GiNaC::ex& operand : SortedOperands(e)) {
        const Signed factor = VisitSigned(operand);
        negative = negative != factor.negative;
        const Node& n = (*nodes_)[static_cast<std::size_t>(factor.index)];
        if (n.op == Node::Op::kConstant && n.number.IsOne()) continue;  // a product's ±1
        node.args.push_back(factor.index);
      }
      if (node.args.empty()) return {Constant(Rational(1)), negative};
      if (node.args.size() == 1) return {node.args[0], negative};
      return {Push(std::move(node)), negative};
    }
    if (GiNaC::is_a<GiNaC::power>(e) && GiNaC::is_a<GiNaC::numeric>(e.op(1)) &&
        GiNaC::ex_to<GiNaC::numeric>(e.op(1)).is_integer()) {
      const Signed base = VisitSigned(e.op(0));
      Node node;
      node.op = Node::Op::kPower;
      node.number = ToRational(GiNaC::ex_to<GiNaC::numeric>(e.op(1)));
      node.args.push_back(base.index);
      return {Push(std::move(node)), base.negative && GiNaC::ex_to<GiNaC::numeric>(e.op(1)).is_odd()};
    }
    if (GiNaC::is_a<GiNaC::function>(e) && !GiNaC::is_a<GiNaC::fderivative>(e) && e.nops() == 1) {
      const char code = FunctionCode(GiNaC::ex_to<GiNaC::function>(e).get_name());
      const bool odd = code == 's' || code == 't' || code == 'h' || code == 'a';
      const bool even = code == 'c' || code == '|';
      if (odd || even) {
        const Signed argument = VisitSigned(e.op(0));
        Node node;
        node.op = Node::Op::kFunction;
        node.function = code;
        node.args.push_back(argument.index);
        return {Push(std::move(node)), odd && argument.negative};
      }
    }
    return {Build(e), false};
  }

  // A canonical text of e that does not depend on GiNaC's term order. GiNaC orders the terms of
  // sums and products by hashes seeded with the addresses of type names, so that order (and with
  // it the rounding of every ball sum) changes from run to run; the verifier's answers must not.
  // GiNaC may also write a product's sum with either sign, 4000·(5u − 17x) or −4000·(17x − 5u),
  // by that same order: numbers enter by magnitude (a product's ±1 not at all), so both forms sort
  // alike (BuildSigned then gives them one node list).
  const std::string& Key(const GiNaC::ex& e) {
    if (auto it = keys_.find(e); it != keys_.end()) return it->second;
    std::string key;
    if (GiNaC::is_a<GiNaC::add>(e) || GiNaC::is_a<GiNaC::mul>(e)) {
      const bool product = GiNaC::is_a<GiNaC::mul>(e);
      std::vector<std::string> children;
      for (std::size_t i = 0; i < e.nops(); ++i) {
        const GiNaC::ex& operand = e.op(i);
        if (product && GiNaC::is_a<GiNaC::numeric>(operand) && GiNaC::abs(GiNaC::ex_to<GiNaC::numeric>(operand)).is_equal(1)) continue;
        children.push_back(Key(operand));
      }
      // −P (GiNaC's 1/D may come back as −1·(−D)⁻¹) sorts as P.
      if (product && children.size() == 1) return keys_.emplace(e, children[0]).first->second;
      std::sort(children.begin(), children.end());
      key = GiNaC::is_a<GiNaC::add>(e) ? "+(" : "*(";
      for (const std::string& child : children) key += child + ",";
      key += ")";
    } else if (GiNaC::is_a<GiNaC::power>(e)) {
      key = "^(" + Key(e.op(0)) + "," + Key(e.op(1)) + ")";
    } else if (GiNaC::is_a<GiNaC::function>(e)) {
      key = GiNaC::ex_to<GiNaC::function>(e).get_name() + "(";
      for (std::size_t i = 0; i < e.nops(); ++i) key += Key(e.op(i)) + ",";
      key += ")";
    } else {
      key = GiNaC::is_a<GiNaC::numeric>(e) ? "#" + ExpressionText(GiNaC::abs(GiNaC::ex_to<GiNaC::numeric>(e))) : "$" + ExpressionText(e);
    }
    return keys_.emplace(e, std::move(key)).first->second;
  }

  int Build(const GiNaC::ex& e) {
    if (GiNaC::is_a<GiNaC::numeric>(e)) return Constant(ToRational(GiNaC::ex_to<GiNaC::numeric>(e)));
    if (GiNaC::is_a<GiNaC::symbol>(e)) {
      if (auto it = variables_.find(e); it != variables_.end()) {
        Node node;
        node.op = Node::Op::kVariable;
        node.variable = it->second;
        return Push(std::move(node));
      }
      FailToCompile("unknown symbol '" + ExpressionText(e) + "'");
    }
    if (GiNaC::is_a<GiNaC::constant>(e)) {
      if (!e.is_equal(GiNaC::Pi)) FailToCompile("unsupported constant '" + ExpressionText(e) + "'");
      Node node;
      node.op = Node::Op::kPi;
      return Push(std::move(node));
    }
    if (GiNaC::is_a<GiNaC::power>(e)) {
      const GiNaC::ex& base = e.op(0);
      const GiNaC::ex& exponent = e.op(1);
      if (GiNaC::is_a<GiNaC::numeric>(exponent)) {
        Node node;
        node.op = Node::Op::kPower;
        node.number = ToRational(GiNaC::ex_to<GiNaC::numeric>(exponent));
        node.args.push_back(Visit(base));
        return Push(std::move(node));
      }
      // b^e = exp(e log b): defined for b > 0, which the enclosure of log checks.
      Node log_node;
      log_node.op = Node::Op::kFunction;
      log_node.function = 'l';
      log_node.args.push_back(Visit(base));
      const int log_b = Push(std::move(log_node));
      Node product;
      product.op = Node::Op::kMul;
      product.args = {Visit(exponent), log_b};
      const int e_log_b = Push(std::move(product));
      Node exp_node;
      exp_node.op = Node::Op::kFunction;
      exp_node.function = 'e';
      exp_node.args.push_back(e_log_b);
      return Push(std::move(exp_node));
    }
    if (GiNaC::is_a<GiNaC::function>(e) && !GiNaC::is_a<GiNaC::fderivative>(e)) {
      const std::string name = GiNaC::ex_to<GiNaC::function>(e).get_name();
      const char code = FunctionCode(name);
      if (code == 0 || e.nops() != 1) FailToCompile("unsupported function '" + name + "'");
      Node node;
      node.op = Node::Op::kFunction;
      node.function = code;
      node.args.push_back(Visit(e.op(0)));
      return Push(std::move(node));
    }
    FailToCompile("cannot evaluate '" + ExpressionText(e) + "'");
  }

  std::map<GiNaC::ex, int, GiNaC::ex_is_less> variables_;
  const std::map<GiNaC::ex, GiNaC::ex, GiNaC::ex_is_less>& parameters_;
  std::map<GiNaC::ex, Signed, GiNaC::ex_is_less> seen_;
  std::map<int, int> negated_;
  int minus_one_ = -1;
  std::map<GiNaC::ex, std::string, GiNaC::ex_is_less> keys_;
  std::vector<Node>* nodes_;
  int depth_ = 0;
};

}  // namespace

ExpressionTree ExpressionTree::Compile(const std::vector<GiNaC::ex>& outputs,
                                       const std::vector<GiNaC::symbol>& variables,
                                       const std::map<GiNaC::ex, GiNaC::ex, GiNaC::ex_is_less>& parameters) {
  ExpressionTree tree;
  tree.num_variables_ = static_cast<int>(variables.size());
  Compiler compiler(variables, parameters, &tree.nodes_);
  for (const GiNaC::ex& e : outputs) tree.outputs_.push_back(compiler.Visit(e));
  return tree;
}

}  // namespace stabilis::certify::verify::internal
