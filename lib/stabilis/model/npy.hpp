// NumPy `.npy` files (https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html):
// the binary matrix format of `stabilis place`, `ctrb` and `lyap` beside Matrix Market.
//
// A file is the magic "\x93NUMPY", a version byte pair, the header length (uint16 little-endian
// for version 1.0, uint32 for 2.0 and 3.0), a header that is a Python dict literal
//     {'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }
// (padded with blanks, normally ending in '\n'; 3.0 only allows UTF-8 in it), then the raw data.
//
// Reading accepts versions 1.0, 2.0 and 3.0 and the dtypes
//     f8 f4 (IEEE floats), i8 i4 i2 i1 (signed), u8 u4 u2 u1 (unsigned), b1 (bool: 0 or 1)
// in either byte order ('<' little, '>' big, '=' native, '|' for one-byte types), every value
// converted to double (an i8/u8 beyond 2^53 is rounded to the nearest double); C (row-major) and
// Fortran (column-major) order. A 2-D array of shape (r, c) is an r×c matrix; a 1-D array of
// shape (n,) is read as an n×1 column (numpy's convention for a vector of states or poles); 0-D
// and >2-D arrays, structured, complex, object and string dtypes are refused. Bad files throw
// stabilis::InputError({path, 0, 0}, message) with the byte offset in the message (a binary file
// has no lines): a wrong magic, an unknown version, a header that is not the dict above (unknown
// or missing keys, a shape that is not a tuple of non-negative integers), a data section shorter
// or longer than the shape and dtype say, and non-finite values (NaN or ±inf; like
// ReadMatrixMarket: the solvers downstream assume finite data).
//
// Writing produces version 1.0, dtype '<f8', C order,
// shape (rows, cols), header padded so the data start on a 64-byte boundary, as numpy.save does.
// Doubles round-trip bit for bit.
#pragma once

#include <string>
#include <string_view>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::model {

// Parses the bytes of a .npy file; `file_name` only labels errors. @throws stabilis::InputError
Eigen::MatrixXd ParseNpy(std::string_view bytes, const std::string& file_name = "<input>");

// Reads and parses the file at `path`. @throws stabilis::InputError (also when it cannot be read).
Eigen::MatrixXd ReadNpy(const std::string& path);

// The bytes of a .npy file holding M ('<f8', C order, shape (rows, cols)).
// @throws PreconditionError if M has a non-finite entry (ParseNpy would refuse it).
std::string FormatNpy(const Eigen::MatrixXd& M);

}  // namespace stabilis::model
