// An order of the operands of GiNaC sums and products that is the same in every process.
// GiNaC orders them by hashes seeded with the addresses of type information, so that order
// (and with it the rounding of every floating-point or interval sum built from it) changes from
// one run to the next with the address-space layout. Compilers of expressions into evaluators
// visit operands in the order of a key built from names and values only.
// Private to the library: not installed.
#pragma once

#include <ginac/ginac.h>

#include <cstdint>
#include <map>

namespace stabilis::model::internal {

class StableOrder {
 public:
  // symbol_index: an optional position for each symbol (a compiler's inputs), mixed into the
  // symbol's key so that two symbols of one name still get different keys.
  StableOrder() = default;
  explicit StableOrder(const std::map<GiNaC::ex, std::uint32_t, GiNaC::ex_is_less>* symbol_index)
      : symbol_index_(symbol_index) {}

  // A key of e from names and values only. −x and x get one key (so do x − y and y − x: GiNaC
  // may flip the sign of a sum inside a product, 4000·(5u1 − 17x) or −4000·(17x − 5u1)), so both
  // forms are visited in one order; IEEE negation is exact, so they round alike.
  std::uint64_t Key(const GiNaC::ex& e);

  // The operands of e, sorted by Key (ties by GiNaC's own order).
  GiNaC::exvector SortedOperands(const GiNaC::ex& e);

 private:
  const std::map<GiNaC::ex, std::uint32_t, GiNaC::ex_is_less>* symbol_index_ = nullptr;
  std::map<GiNaC::ex, std::uint64_t, GiNaC::ex_is_less> memo_;
};

}  // namespace stabilis::model::internal
