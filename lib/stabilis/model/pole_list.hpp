// The pole list of `stabilis place --poles "-1, -2, -3+4i, -3-4i"`, and the real lists of other
// options (`stabilis simulate --x0 "1, 0.5, 0" --t-final 2`).
#pragma once

#include <string>
#include <vector>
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

// Comma-separated finite real numbers (decimal literals as std::from_chars reads them, an optional
// leading '+', blanks allowed around each), with the 1-based column of each item's first
// non-blank character, so that a caller can position its own checks (a count, a sign).
// @throws stabilis::InputError at {label, 1, column}: an empty item, a malformed, out-of-range or
//         non-finite number.
struct RealList {
  Eigen::VectorXd values;
  std::vector<int> columns;
};
RealList ParseRealList(std::string_view text, const std::string& label);

}  // namespace stabilis::model
