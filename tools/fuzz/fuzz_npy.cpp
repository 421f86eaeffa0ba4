// libFuzzer target: the NumPy .npy reader (stabilis::model::ParseNpy). The bytes are passed as a
// string_view of libFuzzer's buffer itself, so ASan sees any read past the end of the input.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.hpp"
#include "stabilis/model/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  stabilis::fuzz::ExpectSuccessOrInputError("fuzz.npy", [&] {
    const Eigen::MatrixXd M = stabilis::model::ParseNpy(bytes, "fuzz.npy");
    (void)M.size();
  });
  return 0;
}
