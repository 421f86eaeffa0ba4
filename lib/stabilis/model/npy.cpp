#include "stabilis/model/npy.hpp"

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stabilis/model/error.hpp"

namespace stabilis::model {
namespace {

constexpr std::string_view kNpyMagic = "\x93NUMPY";
// As ParseMatrixMarket: at most 25e6 entries (200 MB of doubles), checked before allocating.
constexpr std::uint64_t kNpyMaxEntries = 25'000'000;

struct NpyDtype {
  char kind = 'f';  // 'f' float, 'i' signed, 'u' unsigned, 'b' bool
  int size = 8;     // bytes per element
  bool big_endian = false;
};

struct NpyHeader {
  std::optional<NpyDtype> dtype;
  std::optional<bool> fortran_order;
  std::optional<std::vector<std::uint64_t>> shape;
};

// A recursive-descent reader of the header's Python dict literal. Offsets in messages are byte
// offsets in the file (the header starts at `base`).
class NpyHeaderParser {
 public:
  NpyHeaderParser(std::string_view text, std::size_t base, const std::string& file)
      : text_(text), base_(base), file_(file) {}

  NpyHeader Parse() {
    NpyHeader header;
    Expect('{', "the header to start with '{'");
    SkipBlanks();
    while (!Accept('}')) {
      const std::size_t key_at = pos_;
      const std::string key = String("a key (a quoted string)");
      Expect(':', "':' after the key '" + key + "'");
      SkipBlanks();
      if (key == "descr") {
        if (header.dtype) Fail(key_at, "the key 'descr' appears twice");
        header.dtype = Dtype();
      } else if (key == "fortran_order") {
        if (header.fortran_order) Fail(key_at, "the key 'fortran_order' appears twice");
        header.fortran_order = Bool();
      } else if (key == "shape") {
        if (header.shape) Fail(key_at, "the key 'shape' appears twice");
        header.shape = Shape();
      } else {
        Fail(key_at, "unknown key '" + key +
                         "' (a .npy header has exactly 'descr', 'fortran_order' and 'shape')");
      }
      SkipBlanks();
      if (Accept(',')) continue;
      Expect('}', "',' or '}' after the value of '" + key + "'");
      break;
    }
    SkipBlanks();
    if (pos_ < text_.size())
      Fail(pos_, "unexpected '" + Shown(pos_) + "' after the header's closing '}'");
    if (!header.dtype) Fail(0, "the header has no 'descr' (the dtype)");
    if (!header.fortran_order) Fail(0, "the header has no 'fortran_order'");
    if (!header.shape) Fail(0, "the header has no 'shape'");
    return header;
  }

 private:
  [[noreturn]] void Fail(std::size_t at, const std::string& what) const {
    throw InputError({file_, 0, 0},
                     "npy header (byte " + std::to_string(base_ + at) + "): " + what);
  }
  std::string Shown(std::size_t at) const {
    if (at >= text_.size()) return "end of header";
    const unsigned char c = static_cast<unsigned char>(text_[at]);
    if (c >= 0x20 && c < 0x7f) return std::string(1, static_cast<char>(c));
    char code[8];
    std::snprintf(code, sizeof code, "\\x%02x", c);
    return code;
  }
  void SkipBlanks() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r'))
      ++pos_;
  }
  bool Accept(char c) {
    SkipBlanks();
    if (pos_ < text_.size() && text_[pos_] == c) return ++pos_, true;
    return false;
  }
  void Expect(char c, const std::string& what) {
    if (!Accept(c)) Fail(pos_, "expected " + what + ", found '" + Shown(pos_) + "'");
  }
  std::string String(const std::string& what) {
    SkipBlanks();
    const std::size_t at = pos_;
    if (pos_ >= text_.size() || (text_[pos_] != '\'' && text_[pos_] != '"'))
      Fail(at, "expected " + what + ", found '" + Shown(at) + "'");
    const char quote = text_[pos_++];
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != quote) {
      if (text_[pos_] == '\\' || text_[pos_] == '\n')
        Fail(pos_, "escapes and line breaks are not supported in a header string");
      ++pos_;
    }
    if (pos_ >= text_.size()) Fail(at, "unterminated string");
    return std::string(text_.substr(start, pos_++ - start));
  }
  bool Bool() {
    using Word = std::pair<std::string_view, bool>;
    for (const auto& [word, value] : {Word{"True", true}, Word{"False", false}}) {
      if (text_.substr(pos_, word.size()) == word) return pos_ += word.size(), value;
    }
    Fail(pos_, "expected 'fortran_order' to be True or False, found '" + Shown(pos_) + "'");
  }
  NpyDtype Dtype() {
    const std::size_t at = pos_;
    if (pos_ < text_.size() && text_[pos_] == '[')
      Fail(at,
           "a structured dtype (a list of fields) is not supported: expected a plain number dtype "
           "such as '<f8'");
    const std::string descr = String("'descr' to be a dtype string such as '<f8'");
    NpyDtype dtype;
    const auto fail = [&](const std::string& why) -> NpyDtype {
      Fail(
          at,
          "dtype '" + descr + "' " + why +
              "; supported: f8 f4 i8 i4 i2 i1 u8 u4 u2 u1 b1 with byte order '<', '>', '=' or '|'");
    };
    if (descr.size() >= 2 && descr[1] == 'c')
      return fail("is complex, which a real matrix cannot hold");
    if (descr.size() != 3) return fail("is not supported");
    const char order = descr[0], kind = descr[1], digit = descr[2];
    if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
      return fail("is not a real number type");
    dtype.kind = kind;
    dtype.size = digit - '0';
    const bool size_ok =
        kind == 'f'   ? (dtype.size == 4 || dtype.size == 8)
        : kind == 'b' ? dtype.size == 1
                      : (dtype.size == 1 || dtype.size == 2 || dtype.size == 4 || dtype.size == 8);
    if (!size_ok) return fail("has an unsupported size");
    if (order == '<' || order == '>') {
      dtype.big_endian = order == '>';
    } else if (order == '=') {
      dtype.big_endian = std::endian::native == std::endian::big;
    } else if (order == '|') {
      if (dtype.size != 1) return fail("needs a byte order ('<' or '>') for a multi-byte type");
    } else {
      return fail("has an unknown byte order '" + std::string(1, order) + "'");
    }
    return dtype;
  }
  std::vector<std::uint64_t> Shape() {
    const std::size_t at = pos_;
    if (pos_ >= text_.size() || text_[pos_] != '(')
      Fail(at, "expected 'shape' to be a tuple such as (3, 4), found '" + Shown(at) + "'");
    ++pos_;
    std::vector<std::uint64_t> shape;
    bool comma = true;  // a tuple of one element needs its trailing comma: "(3,)"
    while (!Accept(')')) {
      SkipBlanks();
      if (!comma) Fail(pos_, "expected ',' or ')' in the shape, found '" + Shown(pos_) + "'");
      const std::size_t digits_at = pos_;
      std::uint64_t value = 0;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') {
        if (value > (UINT64_MAX - 9) / 10) Fail(digits_at, "a dimension in the shape is too large");
        value = value * 10 + static_cast<std::uint64_t>(text_[pos_++] - '0');
      }
      if (pos_ == digits_at)
        Fail(pos_,
             "expected a non-negative integer dimension in the shape, found '" + Shown(pos_) + "'");
      if (pos_ < text_.size() && text_[pos_] == 'L') ++pos_;  // Python 2 long literal (old files)
      shape.push_back(value);
      comma = Accept(',');
    }
    if (shape.size() == 1 && !comma)
      Fail(at, "'shape' (" + std::to_string(shape[0]) + ") is an integer, not a tuple");
    return shape;
  }

  std::string_view text_;
  std::size_t base_;
  const std::string& file_;
  std::size_t pos_ = 0;
};

double NpyLoad(const unsigned char* p, const NpyDtype& t) {
  std::uint64_t bits = 0;
  for (int k = 0; k < t.size; ++k) bits = bits << 8 | (t.big_endian ? p[k] : p[t.size - 1 - k]);
  switch (t.kind) {
    case 'f':
      return t.size == 8
                 ? std::bit_cast<double>(bits)
                 : static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits)));
    case 'i': {
      const int unused = 64 - 8 * t.size;
      return static_cast<double>(static_cast<std::int64_t>(bits << unused) >> unused);
    }
    default:
      return static_cast<double>(bits);  // 'u', 'b'
  }
}

std::uint64_t NpyLittleEndian(std::string_view bytes, std::size_t at, int size) {
  std::uint64_t value = 0;
  for (int k = size - 1; k >= 0; --k)
    value = value << 8 | static_cast<unsigned char>(bytes[at + k]);
  return value;
}

}  // namespace

Eigen::MatrixXd ParseNpy(std::string_view bytes, const std::string& file_name) {
  const auto fail = [&](const std::string& what) -> Eigen::MatrixXd {
    throw InputError({file_name, 0, 0}, what);
  };
  if (bytes.substr(0, kNpyMagic.size()) != kNpyMagic)
    return fail("not a .npy file: it does not start with the magic \"\\x93NUMPY\"");
  if (bytes.size() < 8) return fail("truncated .npy file: the version bytes are missing");
  const int major = static_cast<unsigned char>(bytes[6]),
            minor = static_cast<unsigned char>(bytes[7]);
  if (major < 1 || major > 3 || minor != 0)
    return fail("unsupported .npy format version " + std::to_string(major) + "." +
                std::to_string(minor) + " (supported: 1.0, 2.0, 3.0)");
  const int length_bytes = major == 1 ? 2 : 4;
  const std::size_t header_start = 8 + static_cast<std::size_t>(length_bytes);
  if (bytes.size() < header_start) return fail("truncated .npy file: the header length is missing");
  const std::uint64_t header_length = NpyLittleEndian(bytes, 8, length_bytes);
  if (header_length > bytes.size() - header_start)
    return fail("truncated .npy file: the header of " + std::to_string(header_length) +
                " bytes ends past the end of " + "the file (" + std::to_string(bytes.size()) +
                " bytes)");
  const std::string_view header_text = bytes.substr(header_start, header_length);
  const NpyHeader header = NpyHeaderParser(header_text, header_start, file_name).Parse();
  const std::vector<std::uint64_t>& shape = *header.shape;
  if (shape.empty())
    return fail("a 0-d array (a scalar) is not a matrix: expected shape (rows, cols) or (n,)");
  if (shape.size() > 2)
    return fail("a " + std::to_string(shape.size()) +
                "-d array is not a matrix: expected shape (rows, cols) or (n,)");
  const std::uint64_t rows = shape[0], cols = shape.size() == 2 ? shape[1] : 1;
  if (rows > kNpyMaxEntries || cols > kNpyMaxEntries || (cols > 0 && rows > kNpyMaxEntries / cols))
    return fail("array of shape " + std::to_string(rows) + "x" + std::to_string(cols) +
                " is too large for a dense matrix (at most " + std::to_string(kNpyMaxEntries) +
                " entries)");
  const NpyDtype& dtype = *header.dtype;
  const std::uint64_t count = rows * cols, data_start = header_start + header_length;
  const std::uint64_t expected = count * static_cast<std::uint64_t>(dtype.size),
                      found = bytes.size() - data_start;
  if (found < expected)
    return fail("truncated .npy data: shape and dtype need " + std::to_string(expected) +
                " bytes after the header, " + "the file has " + std::to_string(found));
  if (found > expected)
    return fail("more data than the header declares: " + std::to_string(found - expected) +
                " bytes after the " + std::to_string(count) + " values");
  Eigen::MatrixXd M(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data() + data_start);
  for (std::uint64_t k = 0; k < count; ++k) {
    const double value = NpyLoad(data + k * static_cast<std::uint64_t>(dtype.size), dtype);
    const std::uint64_t i = *header.fortran_order ? k % rows : k / cols;
    const std::uint64_t j = *header.fortran_order ? k / rows : k % cols;
    if (dtype.kind == 'b' && value > 1)
      return fail("bool entry (" + std::to_string(i + 1) + ", " + std::to_string(j + 1) +
                  ") at byte " + std::to_string(data_start + k) + " is neither 0 nor 1");
    if (!std::isfinite(value))
      return fail("entry (" + std::to_string(i + 1) + ", " + std::to_string(j + 1) + ") at byte " +
                  std::to_string(data_start + k * static_cast<std::uint64_t>(dtype.size)) +
                  " is not finite (" +
                  (std::isnan(value) ? "nan"
                   : value > 0       ? "inf"
                                     : "-inf") +
                  ")");
    M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = value;
  }
  return M;
}

Eigen::MatrixXd ReadNpy(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (!file)
    throw InputError({path, 0, 0},
                     std::string("cannot open the matrix file: ") + std::strerror(errno));
  std::string bytes;
  char buffer[1 << 16];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) bytes.append(buffer, got);
  if (std::ferror(file.get())) throw InputError({path, 0, 0}, "cannot read the matrix file");
  return ParseNpy(bytes, path);
}

std::string FormatNpy(const Eigen::MatrixXd& M) {
  if (!M.allFinite()) throw PreconditionError("FormatNpy: the matrix has a non-finite entry");
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" +
                       std::to_string(M.rows()) + ", " + std::to_string(M.cols()) + "), }";
  // magic (6) + version (2) + uint16 length (2) + header + '\n', padded to 64 bytes as numpy.save
  // pads; the header of a 2-d shape is far below version 1.0's limit of 65535 bytes.
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string out(kNpyMagic);
  out += '\x01';
  out += '\0';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  out.reserve(out.size() + 8 * static_cast<std::size_t>(M.size()));
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      const auto bits = std::bit_cast<std::uint64_t>(M(i, j));
      for (int k = 0; k < 8; ++k) out += static_cast<char>((bits >> (8 * k)) & 0xff);
    }
  }
  return out;
}

}  // namespace stabilis::model
