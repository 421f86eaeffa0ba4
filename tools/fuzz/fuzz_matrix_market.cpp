// libFuzzer target: the Matrix Market reader (stabilis::model::ParseMatrixMarket).
// The text is passed as a string_view of libFuzzer's buffer itself (no terminating NUL), so
// ASan sees any read past the end of the input.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.hpp"
#include "stabilis/model/matrix_market.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  stabilis::fuzz::ExpectSuccessOrInputError("fuzz.mtx", [&] {
    const Eigen::MatrixXd M = stabilis::model::ParseMatrixMarket(text, "fuzz.mtx");
    (void)M.size();
  });
  return 0;
}
