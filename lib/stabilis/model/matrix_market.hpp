// Matrix Market files (NIST, https://math.nist.gov/MatrixMarket/formats.html) for dense matrices:
// the I/O of `stabilis lyap --a A.mtx [--s S.mtx] -o R.mtx`.
//
// Reading accepts the real (and integer) matrices
//     %%MatrixMarket matrix coordinate real|integer general|symmetric
//     %%MatrixMarket matrix array      real|integer general|symmetric
// (banner keywords case-insensitive). `coordinate` lists "i j value" with 1-based indices;
// repeated (i, j) entries are summed; `symmetric` stores the lower triangle only (an entry above
// the diagonal is an error) and is mirrored. `array` lists values column by column (for
// `symmetric`: the lower triangle, column by column). Comment lines start with '%'. Bad files throw
// stabilis::InputError with FILE:LINE:COL of the offending token: a malformed banner, an
// unsupported format, field or symmetry, wrong counts, out-of-range indices, non-numeric tokens,
// NaN or infinite values.
//
// Writing produces `matrix array real general` with every value in the shortest decimal form that
// reads back to the same double (std::to_chars, at most 17 significant digits: the value "%.17g"
// denotes, in fewer characters), so doubles round-trip exactly. Files are written atomically: a temporary file in
// the same directory, then rename(2).
//
// Both directions use std::from_chars / std::to_chars on a buffer holding the whole file: an
// 800×800 matrix is read or written in a few tens of milliseconds.
#pragma once

#include <string>
#include <string_view>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::model {

// Parses Matrix Market text; `file_name` only labels error positions.
// @throws stabilis::InputError
Eigen::MatrixXd ParseMatrixMarket(std::string_view text, const std::string& file_name = "<input>");

// Reads and parses the file at `path`. @throws stabilis::InputError (also when it cannot be read).
Eigen::MatrixXd ReadMatrixMarket(const std::string& path);

// `matrix array real general` text of M; `comment` (may contain newlines) goes on '%' lines after
// the banner. @throws stabilis::InputError if M has a non-finite entry (the format cannot hold it).
std::string FormatMatrixMarket(const Eigen::MatrixXd& M, std::string_view comment = {});

// Writes FormatMatrixMarket(M, comment) to `path` atomically.
// @throws stabilis::InputError if the file cannot be written or M is not finite.
void WriteMatrixMarket(const std::string& path, const Eigen::MatrixXd& M, std::string_view comment = {});

}  // namespace stabilis::model
