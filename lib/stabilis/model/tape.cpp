#include "stabilis/model/tape.hpp"

#include "stabilis/model/error.hpp"
#include "stabilis/model/internal/stable_order.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <queue>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace stabilis::model {

int TapeOpArity(TapeOp op) {
  switch (op) {
    case TapeOp::kAdd:
    case TapeOp::kSub:
    case TapeOp::kMul:
    case TapeOp::kMulK:
    case TapeOp::kAxpy:
    case TapeOp::kLinComb:
    case TapeOp::kPow:
      return 2;
    case TapeOp::kMulAdd:
    case TapeOp::kMulSub:
    case TapeOp::kMulAxpy:
      return 3;
    default:
      return 1;
  }
}

namespace {

std::string Print(const GiNaC::ex& e) {
  std::ostringstream out;
  out << e;
  return out.str();
}

[[noreturn]] void Fail(const std::string& message) {
  throw PreconditionError("Tape::Compile: " + message);
}

double RealValue(const GiNaC::numeric& n, const GiNaC::ex& where) {
  if (!n.is_real()) Fail("complex number '" + Print(where) + "' is not supported");
  return n.to_double();
}

// The double function behind a unary operation, used both for constant folding at compile
// time and (inlined by hand) in Evaluate, so that folded and evaluated values agree.
double ApplyUnary(TapeOp op, double x) {
  switch (op) {
    case TapeOp::kSqrt: return std::sqrt(x);
    case TapeOp::kExp: return std::exp(x);
    case TapeOp::kLog: return std::log(x);
    case TapeOp::kSin: return std::sin(x);
    case TapeOp::kCos: return std::cos(x);
    case TapeOp::kTan: return std::tan(x);
    case TapeOp::kTanh: return std::tanh(x);
    case TapeOp::kAtan: return std::atan(x);
    case TapeOp::kAbs: return std::fabs(x);
    case TapeOp::kRecip: return 1.0 / x;
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace

const char* TapeOpToString(TapeOp op) {
  switch (op) {
    case TapeOp::kAdd: return "Add";
    case TapeOp::kSub: return "Sub";
    case TapeOp::kMul: return "Mul";
    case TapeOp::kMulK: return "MulK";
    case TapeOp::kSquare: return "Square";
    case TapeOp::kRecip: return "Recip";
    case TapeOp::kAffine: return "Affine";
    case TapeOp::kAxpy: return "Axpy";
    case TapeOp::kLinComb: return "LinComb";
    case TapeOp::kMulAdd: return "MulAdd";
    case TapeOp::kMulSub: return "MulSub";
    case TapeOp::kMulAxpy: return "MulAxpy";
    case TapeOp::kPowK: return "PowK";
    case TapeOp::kKPow: return "KPow";
    case TapeOp::kPow: return "Pow";
    case TapeOp::kSqrt: return "Sqrt";
    case TapeOp::kExp: return "Exp";
    case TapeOp::kLog: return "Log";
    case TapeOp::kSin: return "Sin";
    case TapeOp::kCos: return "Cos";
    case TapeOp::kTan: return "Tan";
    case TapeOp::kTanh: return "Tanh";
    case TapeOp::kAtan: return "Atan";
    case TapeOp::kAbs: return "Abs";
  }
  return "?";
}

// Translates GiNaC expressions into SSA code (one fresh virtual register per instruction;
// registers 0..n-1 are the inputs), then removes dead code and maps the virtual registers
// onto as few workspace slots as the live ranges allow.
class TapeCompiler {
 public:
  TapeCompiler(const std::vector<GiNaC::symbol>& inputs, const TapeOptions& options)
      : options_(options), num_inputs_(static_cast<std::uint32_t>(inputs.size())) {
    for (std::uint32_t i = 0; i < num_inputs_; ++i) {
      if (!input_index_.emplace(inputs[i], i).second) {
        Fail("input symbol '" + inputs[i].get_name() + "' is listed twice");
      }
    }
  }

  Tape Run(const std::vector<GiNaC::ex>& outputs) {
    std::vector<Operand> results;
    results.reserve(outputs.size());
    for (const GiNaC::ex& e : outputs) results.push_back(Visit(e));
    return Finish(results);
  }

 private:
  // A compiled value: a folded constant or a virtual register.
  struct Operand {
    bool constant = false;
    double value = 0.0;
    std::uint32_t reg = 0;
    static Operand Constant(double v) { return {true, v, 0}; }
    static Operand Register(std::uint32_t r) { return {false, 0.0, r}; }
  };
  // A product k · Π factors with the constant factors folded into k.
  struct Term {
    double k = 1.0;
    GiNaC::exvector factors;          // the symbol-dependent factors, in stable order
    std::vector<std::uint32_t> regs;  // their registers
  };
  using PowerCache = std::map<std::pair<std::uint32_t, long>, std::uint32_t>;

  std::uint32_t Emit(TapeOp op, std::uint32_t a, std::uint32_t b = 0, std::uint32_t c = 0,
                     double k0 = 0.0, double k1 = 0.0) {
    TapeInstruction ins;
    ins.op = op;
    ins.d = num_inputs_ + static_cast<std::uint32_t>(code_.size());
    ins.a = a;
    ins.b = b;
    ins.c = c;
    ins.k0 = k0;
    ins.k1 = k1;
    code_.push_back(ins);
    return ins.d;
  }

  Operand Visit(const GiNaC::ex& e) {
    if (options_.share_subexpressions) {
      auto it = memo_.find(e);
      if (it != memo_.end()) return it->second;
    }
    Operand result = Compute(e);
    if (options_.share_subexpressions) memo_.emplace(e, result);
    return result;
  }

  Operand Compute(const GiNaC::ex& e) {
    if (GiNaC::is_a<GiNaC::numeric>(e)) {
      return Operand::Constant(RealValue(GiNaC::ex_to<GiNaC::numeric>(e), e));
    }
    if (GiNaC::is_a<GiNaC::symbol>(e)) {
      auto it = input_index_.find(e);
      if (it == input_index_.end()) Fail("symbol '" + Print(e) + "' is not among the inputs");
      return Operand::Register(it->second);
    }
    if (GiNaC::is_a<GiNaC::constant>(e)) {
      const GiNaC::ex value = e.evalf();
      if (!GiNaC::is_a<GiNaC::numeric>(value)) Fail("constant '" + Print(e) + "' has no value");
      return Operand::Constant(RealValue(GiNaC::ex_to<GiNaC::numeric>(value), e));
    }
    if (GiNaC::is_a<GiNaC::add>(e)) return ComputeAdd(e);
    if (GiNaC::is_a<GiNaC::mul>(e)) return ComputeMul(e);
    if (GiNaC::is_a<GiNaC::power>(e)) return ComputePower(e);
    if (GiNaC::is_a<GiNaC::fderivative>(e)) {
      Fail("unsupported derivative '" + Print(e) + "' of function '" +
           GiNaC::ex_to<GiNaC::function>(e).get_name() + "'");
    }
    if (GiNaC::is_a<GiNaC::function>(e)) return ComputeFunction(e);
    Fail("unsupported expression '" + Print(e) + "' (GiNaC class " +
         GiNaC::ex_to<GiNaC::basic>(e).class_name() + ")");
  }

  // Operands are visited in an order that is the same in every process (see StableOrder), which
  // makes the tape, and the rounding of every result, the same in every run.
  GiNaC::exvector SortedOperands(const GiNaC::ex& e) { return order_.SortedOperands(e); }

  // Splits a product (or any other expression, as a one-factor product) into k · Π factors.
  Term Decompose(const GiNaC::ex& e) {
    Term term;
    auto add_factor = [&](const GiNaC::ex& f) {
      const Operand o = Visit(f);
      if (o.constant) {
        term.k *= o.value;
      } else {
        term.factors.push_back(f);
        term.regs.push_back(o.reg);
      }
    };
    if (GiNaC::is_a<GiNaC::mul>(e)) {
      for (const GiNaC::ex& f : SortedOperands(e)) add_factor(f);
    } else {
      add_factor(e);
    }
    return term;
  }

  // Register holding Π factors[0..count) (count ≥ 1), shared through the memo.
  std::uint32_t Product(const Term& term, std::size_t count) {
    if (count == 1) return term.regs[0];
    const GiNaC::exvector head(term.factors.begin(), term.factors.begin() + count);
    const GiNaC::ex key = GiNaC::mul(head);
    if (options_.share_subexpressions) {
      auto it = memo_.find(key);
      if (it != memo_.end() && !it->second.constant) return it->second.reg;
    }
    const std::uint32_t prefix = Product(term, count - 1);
    const std::uint32_t reg = Emit(TapeOp::kMul, prefix, term.regs[count - 1]);
    if (options_.share_subexpressions) memo_.emplace(key, Operand::Register(reg));
    return reg;
  }

  std::uint32_t Scale(double k, std::uint32_t reg) {
    if (k == 1.0) return reg;
    return Emit(TapeOp::kAffine, reg, 0, 0, k, 0.0);
  }

  Operand ComputeMul(const GiNaC::ex& e) {
    const Term term = Decompose(e);
    const std::size_t n = term.factors.size();
    if (n == 0) return Operand::Constant(term.k);
    if (n == 1 || term.k == 1.0 || !options_.fuse) {
      return Operand::Register(Scale(term.k, Product(term, n)));
    }
    // k · (Π first n-1) · last in one MulK.
    return Operand::Register(
        Emit(TapeOp::kMulK, Product(term, n - 1), term.regs[n - 1], 0, term.k));
  }

  bool IsShared(const GiNaC::ex& key) const {
    return options_.share_subexpressions && memo_.count(key) > 0;
  }

  Operand ComputeAdd(const GiNaC::ex& e) {
    // Items of the sum: k·w[a] (pair == false) or k·w[a]·w[b] (pair == true).
    struct Item {
      double k;
      std::uint32_t a;
      std::uint32_t b;
      bool pair;
    };
    double c = 0.0;
    std::vector<Item> items;
    for (const GiNaC::ex& t : SortedOperands(e)) {
      const Term term = Decompose(t);
      const std::size_t n = term.factors.size();
      if (n == 0) {
        c += term.k;
      } else if (n == 1) {
        items.push_back({term.k, term.regs[0], 0, false});
      } else if (n == 2 && options_.fuse && !IsShared(GiNaC::mul(term.factors))) {
        // A two-factor product used only here is fused into MulAdd / MulAxpy.
        items.push_back({term.k, term.regs[0], term.regs[1], true});
      } else {
        items.push_back({term.k, Product(term, n), 0, false});
      }
    }
    if (items.empty()) return Operand::Constant(c);

    std::uint32_t acc = 0;
    bool constant_pending = c != 0.0;
    if (!options_.fuse) {
      acc = Scale(items[0].k, items[0].a);
      for (std::size_t i = 1; i < items.size(); ++i) {
        acc = Emit(TapeOp::kAdd, acc, Scale(items[i].k, items[i].a));
      }
      if (constant_pending) acc = Emit(TapeOp::kAffine, acc, 0, 0, 1.0, c);
      return Operand::Register(acc);
    }
    // Start from a single-register item so the constant folds into its Affine; prefer a unit
    // coefficient (no instruction at all when it is +1 and c == 0; ±1 so that the choice does
    // not depend on GiNaC's sign normalization), and with c == 0 take a second
    // single-register item into the same LinComb.
    auto single = [](const Item& it) { return !it.pair; };
    auto first = std::find_if(items.begin(), items.end(), [](const Item& it) {
      return !it.pair && std::fabs(it.k) == 1.0;
    });
    if (first == items.end()) first = std::find_if(items.begin(), items.end(), single);
    auto second = items.end();
    if (first != items.end()) {
      if (first->k == 1.0 && c == 0.0) {
        acc = first->a;
      } else if (c == 0.0) {
        second = std::find_if(items.begin(), items.end(),
                              [&](const Item& it) { return &it != &*first && single(it); });
      }
      if (second != items.end()) {
        acc = Emit(TapeOp::kLinComb, first->a, second->a, 0, first->k, second->k);
      } else if (first->k != 1.0 || c != 0.0) {
        acc = Emit(TapeOp::kAffine, first->a, 0, 0, first->k, c);
      }
      constant_pending = false;
    } else {
      first = items.begin();
      acc = first->k == 1.0 ? Emit(TapeOp::kMul, first->a, first->b)
                            : Emit(TapeOp::kMulK, first->a, first->b, 0, first->k);
    }
    for (auto it = items.begin(); it != items.end(); ++it) {
      if (it == first || it == second) continue;
      if (!it->pair) {
        if (it->k == 1.0) {
          acc = Emit(TapeOp::kAdd, acc, it->a);
        } else if (it->k == -1.0) {
          acc = Emit(TapeOp::kSub, acc, it->a);
        } else {
          acc = Emit(TapeOp::kAxpy, acc, it->a, 0, it->k);
        }
      } else if (it->k == 1.0) {
        acc = Emit(TapeOp::kMulAdd, acc, it->a, it->b);
      } else if (it->k == -1.0) {
        acc = Emit(TapeOp::kMulSub, acc, it->a, it->b);
      } else {
        acc = Emit(TapeOp::kMulAxpy, acc, it->a, it->b, it->k);
      }
    }
    if (constant_pending) acc = Emit(TapeOp::kAffine, acc, 0, 0, 1.0, c);
    return Operand::Register(acc);
  }

  // reg^n by binary powering; intermediate powers are cached per base register.
  Operand IntegerPower(std::uint32_t reg, long n, PowerCache& cache) {
    if (n == 0) return Operand::Constant(1.0);
    if (n == 1) return Operand::Register(reg);
    auto it = cache.find({reg, n});
    if (it != cache.end()) return Operand::Register(it->second);
    std::uint32_t result = 0;
    if (n == -1) {
      result = Emit(TapeOp::kRecip, reg);
    } else if (n < 0) {
      const std::uint32_t inverse = IntegerPower(reg, -1, cache).reg;
      result = IntegerPower(inverse, -n, cache).reg;
    } else if (n % 2 == 0) {
      result = Emit(TapeOp::kSquare, IntegerPower(reg, n / 2, cache).reg);
    } else {
      result = Emit(TapeOp::kMul, IntegerPower(reg, n - 1, cache).reg, reg);
    }
    cache.emplace(std::make_pair(reg, n), result);
    return Operand::Register(result);
  }

  Operand ComputePower(const GiNaC::ex& e) {
    const GiNaC::ex& base = e.op(0);
    const GiNaC::ex& exponent = e.op(1);
    const Operand b = Visit(base);
    constexpr long kMaxChain = 1L << 30;
    if (GiNaC::is_a<GiNaC::numeric>(exponent)) {
      const GiNaC::numeric& n = GiNaC::ex_to<GiNaC::numeric>(exponent);
      const double nd = RealValue(n, exponent);
      if (b.constant) return Operand::Constant(std::pow(b.value, nd));
      PowerCache local;
      PowerCache& cache = options_.share_subexpressions ? power_cache_ : local;
      if (n.is_integer() && std::fabs(nd) <= kMaxChain) {
        return IntegerPower(b.reg, n.to_long(), cache);
      }
      const GiNaC::numeric twice = n * 2;
      if (twice.is_integer() && std::fabs(nd) <= kMaxChain) {
        if (twice.is_equal(GiNaC::numeric(1))) {
          return Operand::Register(Emit(TapeOp::kSqrt, b.reg));
        }
        const Operand root = Visit(GiNaC::sqrt(base));
        return IntegerPower(root.reg, twice.to_long(), cache);
      }
      return Operand::Register(Emit(TapeOp::kPowK, b.reg, 0, 0, nd));
    }
    const Operand x = Visit(exponent);
    if (b.constant && x.constant) return Operand::Constant(std::pow(b.value, x.value));
    if (b.constant) return Operand::Register(Emit(TapeOp::kKPow, x.reg, 0, 0, b.value));
    if (x.constant) return Operand::Register(Emit(TapeOp::kPowK, b.reg, 0, 0, x.value));
    return Operand::Register(Emit(TapeOp::kPow, b.reg, x.reg));
  }

  Operand ComputeFunction(const GiNaC::ex& e) {
    TapeOp op;
    if (is_ex_the_function(e, GiNaC::exp)) {
      op = TapeOp::kExp;
    } else if (is_ex_the_function(e, GiNaC::log)) {
      op = TapeOp::kLog;
    } else if (is_ex_the_function(e, GiNaC::sin)) {
      op = TapeOp::kSin;
    } else if (is_ex_the_function(e, GiNaC::cos)) {
      op = TapeOp::kCos;
    } else if (is_ex_the_function(e, GiNaC::tan)) {
      op = TapeOp::kTan;
    } else if (is_ex_the_function(e, GiNaC::tanh)) {
      op = TapeOp::kTanh;
    } else if (is_ex_the_function(e, GiNaC::atan)) {
      op = TapeOp::kAtan;
    } else if (is_ex_the_function(e, GiNaC::abs)) {
      op = TapeOp::kAbs;
    } else {
      Fail("unsupported function '" + GiNaC::ex_to<GiNaC::function>(e).get_name() + "'");
    }
    const Operand x = Visit(e.op(0));
    if (x.constant) return Operand::Constant(ApplyUnary(op, x.value));
    return Operand::Register(Emit(op, x.reg));
  }

  // Dead-code elimination and register allocation (linear scan over the straight-line code,
  // lowest free slot first), then the output table.
  Tape Finish(const std::vector<Operand>& results) {
    const std::uint32_t num_virtual = num_inputs_ + static_cast<std::uint32_t>(code_.size());
    std::vector<char> live(num_virtual, 0);
    for (const Operand& o : results) {
      if (!o.constant) live[o.reg] = 1;
    }
    for (std::size_t i = code_.size(); i-- > 0;) {
      const TapeInstruction& ins = code_[i];
      if (!live[ins.d]) continue;
      const int arity = TapeOpArity(ins.op);
      live[ins.a] = 1;
      if (arity >= 2) live[ins.b] = 1;
      if (arity >= 3) live[ins.c] = 1;
    }
    std::vector<TapeInstruction> code;
    for (const TapeInstruction& ins : code_) {
      if (live[ins.d]) code.push_back(ins);
    }

    constexpr std::size_t kForever = std::numeric_limits<std::size_t>::max();
    std::vector<std::size_t> last_use(num_virtual, 0);
    for (std::size_t i = 0; i < code.size(); ++i) {
      const int arity = TapeOpArity(code[i].op);
      last_use[code[i].a] = i;
      if (arity >= 2) last_use[code[i].b] = i;
      if (arity >= 3) last_use[code[i].c] = i;
    }
    for (const Operand& o : results) {
      if (!o.constant) last_use[o.reg] = kForever;
    }

    std::vector<std::uint32_t> slot(num_virtual, 0);
    std::priority_queue<std::uint32_t, std::vector<std::uint32_t>, std::greater<>> free_slots;
    std::uint32_t next_slot = num_inputs_;
    for (std::uint32_t i = 0; i < num_inputs_; ++i) slot[i] = i;
    // An input that nobody reads is free from the start.
    std::vector<char> read(num_virtual, 0);
    for (const TapeInstruction& ins : code) {
      const int arity = TapeOpArity(ins.op);
      read[ins.a] = 1;
      if (arity >= 2) read[ins.b] = 1;
      if (arity >= 3) read[ins.c] = 1;
    }
    for (std::uint32_t i = 0; i < num_inputs_; ++i) {
      if (!read[i] && last_use[i] != kForever) free_slots.push(i);
    }
    for (std::size_t i = 0; i < code.size(); ++i) {
      TapeInstruction& ins = code[i];
      const int arity = TapeOpArity(ins.op);
      const std::uint32_t operands[3] = {ins.a, ins.b, ins.c};
      ins.a = slot[operands[0]];
      if (arity >= 2) ins.b = slot[operands[1]];
      if (arity >= 3) ins.c = slot[operands[2]];
      for (int j = 0; j < arity; ++j) {
        const std::uint32_t v = operands[j];
        const bool seen_before = (j >= 1 && v == operands[0]) || (j >= 2 && v == operands[1]);
        if (!seen_before && last_use[v] == i) free_slots.push(slot[v]);
      }
      std::uint32_t s;
      if (!free_slots.empty()) {
        s = free_slots.top();
        free_slots.pop();
      } else {
        s = next_slot++;
      }
      slot[ins.d] = s;
      ins.d = s;
    }

    Tape tape;
    tape.num_inputs_ = num_inputs_;
    tape.num_outputs_ = results.size();
    tape.workspace_size_ = next_slot;
    tape.code_ = std::move(code);
    for (std::uint32_t j = 0; j < results.size(); ++j) {
      if (results[j].constant) {
        tape.constant_stores_.push_back({j, results[j].value});
      } else {
        tape.stores_.push_back({j, slot[results[j].reg]});
      }
    }
    // Many constant outputs (Jacobians are mostly zeros): one block copy of all outputs
    // beats scattered stores; the register outputs then overwrite their places.
    if (!tape.constant_stores_.empty() && 4 * tape.constant_stores_.size() >= results.size()) {
      tape.output_template_.assign(results.size(), 0.0);
      for (const Tape::ConstantStore& s : tape.constant_stores_) {
        tape.output_template_[s.output] = s.value;
      }
    }
    tape.own_workspace_.assign(tape.workspace_size_, 0.0);
    return tape;
  }

  TapeOptions options_;
  std::uint32_t num_inputs_;
  std::map<GiNaC::ex, std::uint32_t, GiNaC::ex_is_less> input_index_;
  std::map<GiNaC::ex, Operand, GiNaC::ex_is_less> memo_;
  internal::StableOrder order_{&input_index_};
  PowerCache power_cache_;
  std::vector<TapeInstruction> code_;  // SSA: instruction i defines register num_inputs_ + i
};

Tape Tape::Compile(const std::vector<GiNaC::ex>& outputs,
                   const std::vector<GiNaC::symbol>& inputs) {
  return Compile(outputs, inputs, TapeOptions{});
}

Tape Tape::Compile(const std::vector<GiNaC::ex>& outputs,
                   const std::vector<GiNaC::symbol>& inputs, const TapeOptions& options) {
  return TapeCompiler(inputs, options).Run(outputs);
}

void Tape::Evaluate(const double* inputs, double* outputs, double* workspace) const {
  double* const w = workspace;
  if (num_inputs_ > 0) std::memcpy(w, inputs, num_inputs_ * sizeof(double));
  const TapeInstruction* ins = code_.data();
  const TapeInstruction* const end = ins + code_.size();
  for (; ins != end; ++ins) {
    switch (ins->op) {
      case TapeOp::kAdd: w[ins->d] = w[ins->a] + w[ins->b]; break;
      case TapeOp::kSub: w[ins->d] = w[ins->a] - w[ins->b]; break;
      case TapeOp::kMul: w[ins->d] = w[ins->a] * w[ins->b]; break;
      case TapeOp::kMulK: w[ins->d] = ins->k0 * w[ins->a] * w[ins->b]; break;
      case TapeOp::kSquare: w[ins->d] = w[ins->a] * w[ins->a]; break;
      case TapeOp::kRecip: w[ins->d] = 1.0 / w[ins->a]; break;
      case TapeOp::kAffine: w[ins->d] = ins->k0 * w[ins->a] + ins->k1; break;
      case TapeOp::kAxpy: w[ins->d] = w[ins->a] + ins->k0 * w[ins->b]; break;
      case TapeOp::kLinComb: w[ins->d] = ins->k0 * w[ins->a] + ins->k1 * w[ins->b]; break;
      case TapeOp::kMulAdd: w[ins->d] = w[ins->a] + w[ins->b] * w[ins->c]; break;
      case TapeOp::kMulSub: w[ins->d] = w[ins->a] - w[ins->b] * w[ins->c]; break;
      case TapeOp::kMulAxpy: w[ins->d] = w[ins->a] + ins->k0 * w[ins->b] * w[ins->c]; break;
      case TapeOp::kPowK: w[ins->d] = std::pow(w[ins->a], ins->k0); break;
      case TapeOp::kKPow: w[ins->d] = std::pow(ins->k0, w[ins->a]); break;
      case TapeOp::kPow: w[ins->d] = std::pow(w[ins->a], w[ins->b]); break;
      case TapeOp::kSqrt: w[ins->d] = std::sqrt(w[ins->a]); break;
      case TapeOp::kExp: w[ins->d] = std::exp(w[ins->a]); break;
      case TapeOp::kLog: w[ins->d] = std::log(w[ins->a]); break;
      case TapeOp::kSin: w[ins->d] = std::sin(w[ins->a]); break;
      case TapeOp::kCos: w[ins->d] = std::cos(w[ins->a]); break;
      case TapeOp::kTan: w[ins->d] = std::tan(w[ins->a]); break;
      case TapeOp::kTanh: w[ins->d] = std::tanh(w[ins->a]); break;
      case TapeOp::kAtan: w[ins->d] = std::atan(w[ins->a]); break;
      case TapeOp::kAbs: w[ins->d] = std::fabs(w[ins->a]); break;
      default: __builtin_unreachable();  // Compile emits only the operations above
    }
  }
  if (!output_template_.empty()) {
    std::memcpy(outputs, output_template_.data(), num_outputs_ * sizeof(double));
  } else {
    for (const ConstantStore& s : constant_stores_) outputs[s.output] = s.value;
  }
  for (const Store& s : stores_) outputs[s.output] = w[s.reg];
}

void Tape::Evaluate(const double* inputs, double* outputs) {
  Evaluate(inputs, outputs, own_workspace_.data());
}

std::string Tape::Listing() const {
  std::ostringstream out;
  out << "tape: " << num_inputs_ << " inputs in r0..r" << (num_inputs_ == 0 ? 0 : num_inputs_ - 1)
      << ", " << code_.size() << " instructions, " << workspace_size_ << " registers\n";
  for (const TapeInstruction& ins : code_) {
    out << "r" << ins.d << " = " << TapeOpToString(ins.op) << " r" << ins.a;
    const int arity = TapeOpArity(ins.op);
    if (arity >= 2) out << " r" << ins.b;
    if (arity >= 3) out << " r" << ins.c;
    if (ins.op == TapeOp::kMulK || ins.op == TapeOp::kAffine || ins.op == TapeOp::kAxpy ||
        ins.op == TapeOp::kLinComb ||
        ins.op == TapeOp::kMulAxpy || ins.op == TapeOp::kPowK || ins.op == TapeOp::kKPow) {
      out << " k0=" << ins.k0;
    }
    if (ins.op == TapeOp::kAffine || ins.op == TapeOp::kLinComb) out << " k1=" << ins.k1;
    out << "\n";
  }
  for (const Store& s : stores_) out << "y" << s.output << " = r" << s.reg << "\n";
  for (const ConstantStore& s : constant_stores_) out << "y" << s.output << " = " << s.value << "\n";
  return out.str();
}

}  // namespace stabilis::model
