// SHA-256 of a byte string, as lower-case hex: the identity of a spec file or a design document
// (design.json records its spec's hash; exported headers record their design's).
#pragma once

#include <string>
#include <string_view>

namespace stabilis::model {

std::string Sha256Hex(std::string_view bytes);

}  // namespace stabilis::model
