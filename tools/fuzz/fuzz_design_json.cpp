// libFuzzer target: the design.json reader (stabilis::report::DesignArtifactFromText).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "stabilis/report/design_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  stabilis::fuzz::ExpectSuccessOrInputError("design.json", [&] {
    namespace report = stabilis::report;
    const report::DesignArtifact doc = report::DesignArtifactFromText(text, "design.json");
    (void)report::ClaimOf(doc, "design.json");
    // What reads must write, and read back to the same document.
    const nlohmann::json written = report::DesignArtifactToJson(doc);
    if (report::DesignArtifactToJson(report::DesignArtifactFromJson(written, "written")) != written) __builtin_trap();
  });
  return 0;
}
