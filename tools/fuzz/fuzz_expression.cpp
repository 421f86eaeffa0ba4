// libFuzzer target: the expression parser (stabilis::model::ParseExpression) and the exact
// decimal reader (ParseExactDecimal) on the same bytes.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

#include "fuzz_common.hpp"
#include "stabilis/model/expression.hpp"

namespace {

// States, inputs and parameters of the bundled problems, so that their dynamics lines (the seed
// corpus) parse completely; `forbidden` is declared but rejected by the lookup itself, as the
// spec reader does for an input used where only parameters are allowed.
const std::map<std::string, GiNaC::ex>& Symbols() {
  static const auto* table = [] {
    auto* t = new std::map<std::string, GiNaC::ex>;
    for (const char* name : {"x1", "x2", "x3", "x4", "x5", "x6", "u1", "u2", "u3", "p",
                             "Rm", "Tm", "VA", "VC", "Nm", "Fm", "Pop", "Ac", "Kr",
                             "J1", "J2", "J3", "J13", "M", "g", "m1", "m2", "m3"}) {
      (*t)[name] = GiNaC::symbol(name);
    }
    (*t)["half"] = GiNaC::numeric(1, 2);  // a name bound to a value (operating points do this)
    return t;
  }();
  return *table;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const stabilis::SourcePosition where{"fuzz.expr", 3, 7};
  const stabilis::model::SymbolLookup lookup =
      [](const std::string& name,
         const stabilis::SourcePosition& at) -> std::optional<GiNaC::ex> {
    if (name == "forbidden") throw stabilis::InputError(at, "'forbidden' may not be used here");
    const auto& table = Symbols();
    auto found = table.find(name);
    if (found == table.end()) return std::nullopt;
    return found->second;
  };
  stabilis::fuzz::ExpectSuccessOrInputError("fuzz.expr", [&] {
    (void)stabilis::model::ParseExpression(text, where, lookup);
  });
  stabilis::fuzz::ExpectSuccessOrInputError("fuzz.expr", [&] {
    (void)stabilis::model::ParseExactDecimal(text);
  });
  return 0;
}
