// libFuzzer target: the YAML plant-spec reader (stabilis::model::ParsePlantSpec).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "stabilis/model/spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  stabilis::fuzz::ExpectSuccessOrInputError("fuzz.yaml", [&] {
    const stabilis::model::PlantSpec spec = stabilis::model::ParsePlantSpec(text, "fuzz.yaml");
    (void)spec.ParameterValues();
  });
  return 0;
}
