#include "stabilis/model/internal/stable_order.hpp"

#include <algorithm>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace stabilis::model::internal {
namespace {

std::uint64_t Mix(std::uint64_t h, std::uint64_t k) {
  std::uint64_t z = h + 0x9e3779b97f4a7c15ULL + (k << 6) + (k >> 2);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t TextKey(const std::string& s) { return std::hash<std::string>{}(s); }

std::string AtomText(const GiNaC::ex& e) {
  std::ostringstream out;
  out << e;
  return out.str();
}

}  // namespace

std::uint64_t StableOrder::Key(const GiNaC::ex& e) {
  if (auto it = memo_.find(e); it != memo_.end()) return it->second;
  std::uint64_t key = 0;
  if (GiNaC::is_a<GiNaC::symbol>(e)) {
    std::uint64_t index = ~0ULL;
    if (symbol_index_ != nullptr) {
      if (auto found = symbol_index_->find(e); found != symbol_index_->end()) index = found->second;
    }
    key = Mix(TextKey("symbol " + AtomText(e)), index);
  } else if (GiNaC::is_a<GiNaC::numeric>(e)) {
    key = TextKey("number " + AtomText(GiNaC::abs(e)));
  } else if (GiNaC::is_a<GiNaC::constant>(e)) {
    key = TextKey("constant " + AtomText(e));
  } else if (GiNaC::is_a<GiNaC::mul>(e)) {
    // The coefficient counts by its magnitude, and not at all when that is 1.
    std::vector<std::uint64_t> children;
    GiNaC::numeric coefficient = 1;
    for (std::size_t i = 0; i < e.nops(); ++i) {
      if (GiNaC::is_a<GiNaC::numeric>(e.op(i))) {
        coefficient *= GiNaC::ex_to<GiNaC::numeric>(e.op(i));
      } else {
        children.push_back(Key(e.op(i)));
      }
    }
    if (!GiNaC::abs(coefficient).is_equal(1)) children.push_back(Key(coefficient));
    if (children.size() == 1) {
      key = children[0];
    } else {
      std::sort(children.begin(), children.end());
      key = TextKey("mul");
      for (std::uint64_t k : children) key = Mix(key, k);
    }
  } else {
    const bool commutative = GiNaC::is_a<GiNaC::add>(e);
    std::string head = GiNaC::ex_to<GiNaC::basic>(e).class_name();
    if (GiNaC::is_a<GiNaC::function>(e)) head += " " + GiNaC::ex_to<GiNaC::function>(e).get_name();
    std::vector<std::uint64_t> children;
    for (std::size_t i = 0; i < e.nops(); ++i) children.push_back(Key(e.op(i)));
    if (commutative) std::sort(children.begin(), children.end());
    key = TextKey(head);
    for (std::uint64_t k : children) key = Mix(key, k);
  }
  memo_.emplace(e, key);
  return key;
}

GiNaC::exvector StableOrder::SortedOperands(const GiNaC::ex& e) {
  std::vector<std::pair<std::uint64_t, GiNaC::ex>> keyed;
  for (std::size_t i = 0; i < e.nops(); ++i) keyed.emplace_back(Key(e.op(i)), e.op(i));
  std::sort(keyed.begin(), keyed.end(), [](const auto& l, const auto& r) {
    if (l.first != r.first) return l.first < r.first;
    return GiNaC::ex_is_less()(l.second, r.second);
  });
  GiNaC::exvector sorted;
  sorted.reserve(keyed.size());
  for (auto& [key, op] : keyed) sorted.push_back(op);
  return sorted;
}

}  // namespace stabilis::model::internal
