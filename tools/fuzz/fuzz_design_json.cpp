// libFuzzer target: the design.json reader (stabilis::report::ParseDesignDocument).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "stabilis/report/design_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  stabilis::fuzz::ExpectSuccessOrInputError("design.json", [&] {
    const stabilis::report::DesignDocument doc =
        stabilis::report::ParseDesignDocument(text, "design.json");
    (void)doc.A.size();
  });
  return 0;
}
