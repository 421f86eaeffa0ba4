// The pole list of `stabilis place --poles "-1, -2, -3+4i, -3-4i"`.
#pragma once

#include <string>
#include <string_view>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::model {

// Parses comma-separated real or complex numbers: "a", "bi", "a+bi", "a-bi", "i", "-i" (the
// imaginary unit written 'i' or 'j', blanks allowed anywhere except inside a number), and
// requires every non-real pole to come with its conjugate (|λ − conj μ| ≤ 8 ε |λ|, the pairing
// rule of design::PlacePoles): a real gain K cannot place one of a pair alone.
// @throws stabilis::InputError at {label, 1, column} (1-based column in `text`): an empty item,
//         a malformed or non-finite number, or a pole without its conjugate.
Eigen::VectorXcd ParsePoleList(std::string_view text, const std::string& label);

}  // namespace stabilis::model
