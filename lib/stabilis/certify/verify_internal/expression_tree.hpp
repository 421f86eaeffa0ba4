// The spec's expressions as the verifier's own straight-line program, evaluated over any of the
// verifier's number types (Real, Ball, Dual<·>, Taylor2<·>; jets.hpp).
//
// The tree is read off the parsed GiNaC expressions node by node (numbers, symbols, π, sums,
// products, powers and the grammar's functions, problems/README.md "Expressions"); GiNaC's own
// arithmetic (evalf, subs, diff, series) is never called, nor is the design path's tape. A
// parameter symbol is replaced by its exact value expression, compiled the same way.
// Identical subexpressions are compiled once (GiNaC shares them; the map below finds the rest).
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <string>
#include <vector>

#include "stabilis/certify/verify_internal/ball.hpp"
#include "stabilis/certify/verify_internal/jets.hpp"

namespace stabilis::certify::verify::internal {

class ExpressionTree {
 public:
  struct Node {
    enum class Op { kConstant, kPi, kVariable, kAdd, kMul, kPower, kFunction };
    Op op = Op::kConstant;
    std::vector<int> args;  // earlier nodes
    int variable = -1;      // kVariable
    Rational number;        // kConstant: the value; kPower: the exponent (args = {base})
    char function = 0;      // kFunction: s c t e l h a | (jets.hpp DerivativesOf)
  };

  // Compiles `outputs` over `variables`; `parameters` maps a parameter symbol to its value (an
  // expression of numbers and other parameters). @throws InputError naming the first node the
  // verifier cannot evaluate (a float or complex number, an unknown symbol or function, a
  // symbolic exponent of a base that is not provably positive is evaluated as exp(q log b)).
  static ExpressionTree Compile(const std::vector<GiNaC::ex>& outputs, const std::vector<GiNaC::symbol>& variables,
                                const std::map<GiNaC::ex, GiNaC::ex, GiNaC::ex_is_less>& parameters);

  int num_variables() const { return num_variables_; }
  int num_outputs() const { return static_cast<int>(outputs_.size()); }
  int num_nodes() const { return static_cast<int>(nodes_.size()); }

  // The outputs for `inputs` (one per variable); `zero` is any value of T (it gives jets their
  // dimension).
  template <typename T>
  std::vector<T> Evaluate(const std::vector<T>& inputs, const T& zero) const {
    std::vector<T> v;
    v.reserve(nodes_.size());
    for (const Node& node : nodes_) {
      switch (node.op) {
        case Node::Op::kConstant: v.push_back(FromRational(node.number, zero)); break;
        case Node::Op::kPi: v.push_back(PiLike(zero)); break;
        case Node::Op::kVariable: v.push_back(inputs[static_cast<std::size_t>(node.variable)]); break;
        case Node::Op::kAdd: {
          T sum = v[static_cast<std::size_t>(node.args[0])];
          for (std::size_t k = 1; k < node.args.size(); ++k) sum = sum + v[static_cast<std::size_t>(node.args[k])];
          v.push_back(std::move(sum));
          break;
        }
        case Node::Op::kMul: {
          T product = v[static_cast<std::size_t>(node.args[0])];
          for (std::size_t k = 1; k < node.args.size(); ++k) {
            product = product * v[static_cast<std::size_t>(node.args[k])];
          }
          v.push_back(std::move(product));
          break;
        }
        case Node::Op::kPower: v.push_back(Power(v[static_cast<std::size_t>(node.args[0])], node.number)); break;
        case Node::Op::kFunction:
          v.push_back(ApplyFunction(node.function, v[static_cast<std::size_t>(node.args[0])]));
          break;
      }
    }
    std::vector<T> out;
    out.reserve(outputs_.size());
    for (int k : outputs_) out.push_back(v[static_cast<std::size_t>(k)]);
    return out;
  }

 private:
  int num_variables_ = 0;
  std::vector<Node> nodes_;
  std::vector<int> outputs_;
};

}  // namespace stabilis::certify::verify::internal
