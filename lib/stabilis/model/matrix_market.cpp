#include "stabilis/model/matrix_market.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "stabilis/model/error.hpp"

namespace stabilis::model {
namespace {

// A position-tracking reader over the whole text.
class Scanner {
 public:
  Scanner(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  [[noreturn]] void Fail(std::size_t at, const std::string& message) const {
    throw InputError(Where(at), message);
  }
  SourcePosition Where(std::size_t at) const {
    // Line and column of byte `at` (counted on demand: errors are rare, parsing stays fast).
    int line = 1;
    std::size_t line_start = 0;
    for (std::size_t k = 0; k < at && k < text_.size(); ++k)
      if (text_[k] == '\n') ++line, line_start = k + 1;
    return {file_, line, static_cast<int>(at - line_start) + 1};
  }
  std::size_t pos() const { return pos_; }
  bool AtEnd() const { return pos_ >= text_.size(); }

  // The rest of the current line (without the newline), consuming it.
  std::string_view Line() {
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::string_view line = text_.substr(start, pos_ - start);
    if (pos_ < text_.size()) ++pos_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }

  // Position of the next token (or of the end) without consuming it.
  std::size_t Peek() const {
    Scanner probe = *this;
    std::size_t at = 0;
    probe.Token(&at);
    return at;
  }

  // Skips blanks, newlines and '%' comments (to the end of their line); returns the next token (empty at end).
  std::string_view Token(std::size_t* start) {
    for (;;) {
      while (pos_ < text_.size() && IsSpace(text_[pos_])) ++pos_;
      if (pos_ < text_.size() && text_[pos_] == '%') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
        continue;
      }
      break;
    }
    *start = pos_;
    while (pos_ < text_.size() && !IsSpace(text_[pos_])) ++pos_;
    return text_.substr(*start, pos_ - *start);
  }

  long Integer(const char* what) {
    std::size_t at = 0;
    const std::string_view token = Token(&at);
    if (token.empty()) Fail(at, std::string("unexpected end of file: expected ") + what);
    long value = 0;
    const char* first = token.data();
    // from_chars takes no '+'; skip one, but not before a second sign ("+-1" is not a number).
    if (*first == '+' && token.size() > 1 && first[1] != '-' && first[1] != '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size())
      Fail(at, std::string("expected ") + what + " (an integer), found '" + std::string(token) + "'");
    return value;
  }

  double Real(const char* what) {
    std::size_t at = 0;
    const std::string_view token = Token(&at);
    if (token.empty()) Fail(at, std::string("unexpected end of file: expected ") + what);
    double value = 0.0;
    const char* first = token.data();
    if (*first == '+' && token.size() > 1 && first[1] != '-' && first[1] != '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, token.data() + token.size(), value);
    if (ec == std::errc::result_out_of_range)
      Fail(at, std::string("value '") + std::string(token) + "' of " + what + " is out of the double range");
    if (ec != std::errc() || ptr != token.data() + token.size())
      Fail(at, std::string("expected ") + what + " (a real number), found '" + std::string(token) + "'");
    if (!std::isfinite(value))
      Fail(at, std::string("expected ") + what + " to be finite, found '" + std::string(token) + "'");
    return value;
  }

 private:
  static bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
};

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::vector<std::pair<std::string_view, std::size_t>> Words(std::string_view line) {
  std::vector<std::pair<std::string_view, std::size_t>> words;
  std::size_t k = 0;
  while (k < line.size()) {
    while (k < line.size() && (line[k] == ' ' || line[k] == '\t')) ++k;
    const std::size_t start = k;
    while (k < line.size() && line[k] != ' ' && line[k] != '\t') ++k;
    if (k > start) words.emplace_back(line.substr(start, k - start), start);
  }
  return words;
}

}  // namespace

Eigen::MatrixXd ParseMatrixMarket(std::string_view text, const std::string& file_name) {
  Scanner in(text, file_name);
  const std::size_t banner_at = in.pos();
  const std::string_view banner = in.Line();
  const auto words = Words(banner);
  if (words.empty() || Lower(words[0].first) != "%%matrixmarket")
    in.Fail(banner_at, "expected the banner '%%MatrixMarket matrix array|coordinate real general|symmetric'");
  if (words.size() != 5)
    in.Fail(banner_at, "the banner must have 5 words ('%%MatrixMarket matrix FORMAT FIELD SYMMETRY'), found " +
                           std::to_string(words.size()));
  auto word_at = [&](int k) { return banner_at + words[static_cast<std::size_t>(k)].second; };
  if (Lower(words[1].first) != "matrix")
    in.Fail(word_at(1), "expected object 'matrix', found '" + std::string(words[1].first) + "'");
  const std::string format = Lower(words[2].first);
  if (format != "array" && format != "coordinate")
    in.Fail(word_at(2), "expected format 'array' or 'coordinate', found '" + std::string(words[2].first) + "'");
  const std::string field = Lower(words[3].first);
  if (field != "real" && field != "integer" && field != "double")
    in.Fail(word_at(3), "expected field 'real' or 'integer', found '" + std::string(words[3].first) + "'");
  const std::string symmetry = Lower(words[4].first);
  if (symmetry != "general" && symmetry != "symmetric")
    in.Fail(word_at(4),
            "expected symmetry 'general' or 'symmetric', found '" + std::string(words[4].first) + "'");
  const bool coordinate = format == "coordinate";
  const bool symmetric = symmetry == "symmetric";

  const std::size_t size_at = in.pos();
  const long rows = in.Integer("the number of rows");
  const long cols = in.Integer("the number of columns");
  if (rows < 0 || cols < 0) in.Fail(size_at, "matrix dimensions must be non-negative");
  // The matrix is allocated (and zeroed) before its entries are read, so a header of a few bytes
  // must not ask for gigabytes (found by fuzzing): at most kMaxDenseEntries entries (200 MB of
  // doubles, e.g. 5000x5000, far beyond what the O(n^3) dense solvers handle) and dimensions.
  constexpr long kMaxDenseEntries = 25'000'000;
  if (rows > kMaxDenseEntries || cols > kMaxDenseEntries ||
      static_cast<double>(rows) * static_cast<double>(cols) > static_cast<double>(kMaxDenseEntries))
    in.Fail(size_at, "matrix of " + std::to_string(rows) + "x" + std::to_string(cols) +
                         " is too large for a dense matrix (at most " + std::to_string(kMaxDenseEntries) +
                         " entries)");
  if (symmetric && rows != cols)
    in.Fail(size_at, "a symmetric matrix must be square, found " + std::to_string(rows) + "x" + std::to_string(cols));

  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows, cols);
  if (coordinate) {
    const std::size_t nnz_at = in.pos();
    const long nnz = in.Integer("the number of entries");
    // Repeated entries are allowed (summed), so nnz is not bounded by the size.
    if (nnz < 0) in.Fail(nnz_at, "the number of entries must be non-negative");
    for (long k = 0; k < nnz; ++k) {
      const std::size_t at = in.Peek();
      if (at >= text.size())
        in.Fail(at, "unexpected end of file: expected " + std::to_string(nnz) + " entries, found " + std::to_string(k));
      const long i = in.Integer("a row index");
      if (i < 1 || i > rows)
        in.Fail(at, "row index " + std::to_string(i) + " out of range 1.." + std::to_string(rows));
      const std::size_t col_at = in.Peek();
      const long j = in.Integer("a column index");
      if (j < 1 || j > cols)
        in.Fail(col_at, "column index " + std::to_string(j) + " out of range 1.." + std::to_string(cols));
      if (symmetric && i < j)
        in.Fail(at, "entry (" + std::to_string(i) + ", " + std::to_string(j) +
                        ") lies above the diagonal; a symmetric file stores the lower triangle only");
      const double v = in.Real("a value");
      M(i - 1, j - 1) += v;
      if (symmetric && i != j) M(j - 1, i - 1) += v;
    }
  } else {
    for (long j = 0; j < cols; ++j) {
      for (long i = symmetric ? j : 0; i < rows; ++i) {
        const std::size_t at = in.Peek();
        {
          if (at >= text.size()) {
            const long expected = symmetric ? rows * (rows + 1) / 2 : rows * cols;
            const long found = symmetric ? j * rows - j * (j - 1) / 2 + (i - j) : j * rows + i;
            in.Fail(at, "unexpected end of file: expected " + std::to_string(expected) + " values, found " +
                            std::to_string(found));
          }
        }
        const double v = in.Real("a value");
        M(i, j) = v;
        if (symmetric) M(j, i) = v;
      }
    }
  }
  std::size_t extra_at = 0;
  const std::string_view extra = in.Token(&extra_at);
  if (!extra.empty())
    in.Fail(extra_at, "more data than the header declares: unexpected '" + std::string(extra) + "'");
  return M;
}

Eigen::MatrixXd ReadMatrixMarket(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw InputError({path, 0, 0}, std::string("cannot open the matrix file: ") + std::strerror(errno));
  std::string text;
  char buffer[1 << 16];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) text.append(buffer, got);
  if (std::ferror(file.get())) throw InputError({path, 0, 0}, "cannot read the matrix file");
  return ParseMatrixMarket(text, path);
}

std::string FormatMatrixMarket(const Eigen::MatrixXd& M, std::string_view comment) {
  std::string out = "%%MatrixMarket matrix array real general\n";
  std::size_t start = 0;
  while (!comment.empty() && start <= comment.size()) {
    const std::size_t end = std::min(comment.find('\n', start), comment.size());
    out += "% ";
    out.append(comment.substr(start, end - start));
    out += '\n';
    start = end + 1;
  }
  out += std::to_string(M.rows()) + " " + std::to_string(M.cols()) + "\n";
  const std::size_t header = out.size();
  out.resize(header + static_cast<std::size_t>(M.size()) * 26);
  char* p = out.data() + header;
  char* const end = out.data() + out.size();
  for (Eigen::Index j = 0; j < M.cols(); ++j) {
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      const double v = M(i, j);
      if (!std::isfinite(v))
        throw PreconditionError("WriteMatrixMarket: entry (" + std::to_string(i + 1) + ", " + std::to_string(j + 1) +
                                 ") is not finite");
      const auto result = std::to_chars(p, end, v);
      p = result.ptr;
      *p++ = '\n';
    }
  }
  out.resize(static_cast<std::size_t>(p - out.data()));
  return out;
}

void WriteMatrixMarket(const std::string& path, const Eigen::MatrixXd& M, std::string_view comment) {
  const std::string text = FormatMatrixMarket(M, comment);
  std::string temp = path + ".tmp.XXXXXX";
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) throw InputError({path, 0, 0}, std::string("cannot create the output file: ") + std::strerror(errno));
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t w = ::write(fd, text.data() + written, text.size() - written);
    if (w < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(temp.c_str());
      throw InputError({path, 0, 0}, "cannot write the output file: " + why);
    }
    written += static_cast<std::size_t>(w);
  }
  // mkstemp creates 0600; give the result the usual rw-r--r-- (umask is process state, not read here).
  ::fchmod(fd, 0644);
  if (::close(fd) != 0 || std::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(temp.c_str());
    throw InputError({path, 0, 0}, "cannot write the output file: " + why);
  }
}

}  // namespace stabilis::model
