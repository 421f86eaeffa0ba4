#include "stabilis/model/pole_list.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "stabilis/model/error.hpp"

namespace stabilis::model {
namespace {

struct PoleListItem {
  std::complex<double> value;
  int column = 0;    // 1-based, of the item's first non-blank character
  std::string text;  // the item without blanks
};

class PoleListParser {
 public:
  PoleListParser(std::string_view text, const std::string& label) : text_(text), label_(label) {}

  std::vector<PoleListItem> Items() {
    std::vector<PoleListItem> items;
    std::size_t start = 0;
    for (;;) {
      const std::size_t end = std::min(text_.find(',', start), text_.size());
      items.push_back(Item(start, end));
      if (end == text_.size()) return items;
      start = end + 1;
    }
  }

  [[noreturn]] void Fail(std::size_t at, const std::string& what) const {
    throw InputError({label_, 1, static_cast<int>(at) + 1}, what);
  }

 private:
  // One item of [start, end): its non-blank characters, each with its offset in text_.
  PoleListItem Item(std::size_t start, std::size_t end) {
    std::string compact;
    offsets_.clear();
    for (std::size_t k = start; k < end; ++k) {
      if (text_[k] == ' ' || text_[k] == '\t') continue;
      compact += text_[k];
      offsets_.push_back(k);
    }
    if (compact.empty())
      Fail(start, "expected a pole (a number such as -2 or -3+4i), found an empty item");
    offsets_.push_back(end);
    const char last = compact.back();
    if (last != 'i' && last != 'j')
      return {{Number(compact, 0, compact.size(), false), 0.0}, At(0), compact};
    // a+bi: the imaginary part starts at the last sign that is not the first character and does
    // not follow an exponent's 'e'.
    std::size_t split = 0;
    for (std::size_t k = compact.size() - 1; k-- > 1;) {
      if ((compact[k] == '+' || compact[k] == '-') && compact[k - 1] != 'e' &&
          compact[k - 1] != 'E') {
        split = k;
        break;
      }
    }
    const double re = split > 0 ? Number(compact, 0, split, false) : 0.0;
    const double im = Number(compact, split, compact.size() - 1, true);
    return {{re, im}, At(0), compact};
  }

  int At(std::size_t k) const { return static_cast<int>(offsets_[k]) + 1; }

  // The number compact[first, last); an imaginary part may be "", "+" or "-" (a unit).
  double Number(const std::string& compact, std::size_t first, std::size_t last,
                bool imaginary) const {
    std::size_t from = first;
    double sign = 1.0;
    if (from < last && (compact[from] == '+' || compact[from] == '-'))
      sign = compact[from++] == '-' ? -1.0 : 1.0;
    if (imaginary && from == last) return sign;
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(compact.data() + from, compact.data() + last, value);
    const std::size_t stop = static_cast<std::size_t>(ptr - compact.data());
    const std::string shown = compact.substr(first, last - first);
    if (ec == std::errc::result_out_of_range)
      Fail(offsets_[first], "'" + shown + "' is out of the double range");
    if (ec != std::errc() || (from < last && (compact[from] == '+' || compact[from] == '-')))
      Fail(offsets_[from], "expected a number (such as -2, 1.5e3 or -3+4i), found '" + shown + "'");
    if (stop != last) {
      const bool unit = !imaginary && (compact[stop] == 'i' || compact[stop] == 'j');
      Fail(offsets_[stop], unit
                               ? "the imaginary unit goes last: write a+bi, found '" + compact + "'"
                               : "unexpected '" + std::string(1, compact[stop]) +
                                     "' in the pole '" + compact + "'");
    }
    if (!std::isfinite(value))
      Fail(offsets_[first], "a pole must be finite, found '" + shown + "'");
    return sign * value;
  }

  std::string_view text_;
  const std::string& label_;
  std::vector<std::size_t> offsets_;
};

}  // namespace

Eigen::VectorXcd ParsePoleList(std::string_view text, const std::string& label) {
  PoleListParser parser(text, label);
  const std::vector<PoleListItem> items = parser.Items();
  const double eps = std::numeric_limits<double>::epsilon();
  std::vector<bool> paired(items.size(), false);
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::complex<double> z = items[k].value;
    if (z.imag() == 0 || paired[k]) continue;
    for (std::size_t l = k + 1; l < items.size() && !paired[k]; ++l) {
      if (!paired[l] && std::abs(items[l].value - std::conj(z)) <= 8 * eps * std::abs(z))
        paired[k] = paired[l] = true;
    }
    if (!paired[k]) {
      throw InputError({label, 1, items[k].column},
                       "the complex pole '" + items[k].text +
                           "' has no conjugate among the poles: a real gain places complex poles "
                           "in conjugate pairs");
    }
  }
  Eigen::VectorXcd poles(static_cast<Eigen::Index>(items.size()));
  for (std::size_t k = 0; k < items.size(); ++k)
    poles(static_cast<Eigen::Index>(k)) = items[k].value;
  return poles;
}

RealList ParseRealList(std::string_view text, const std::string& label) {
  auto fail = [&](std::size_t at, const std::string& what) {
    throw InputError({label, 1, static_cast<int>(at) + 1}, what);
  };
  std::vector<double> values;
  std::vector<int> columns;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    std::size_t first = start, last = end;
    while (first < last && (text[first] == ' ' || text[first] == '\t')) ++first;
    while (last > first && (text[last - 1] == ' ' || text[last - 1] == '\t')) --last;
    if (first == last) fail(start, "expected a number (such as -0.5 or 1e3), found an empty item");
    const std::string_view item = text.substr(first, last - first);
    const std::size_t skip = item[0] == '+' && item.size() > 1 && item[1] != '-' && item[1] != '+' ? 1 : 0;
    double value = 0;
    const auto [ptr, ec] = std::from_chars(item.data() + skip, item.data() + item.size(), value);
    const std::size_t stop = static_cast<std::size_t>(ptr - item.data());
    const std::string shown(item);
    if (ec == std::errc::result_out_of_range) fail(first, "'" + shown + "' is out of the double range");
    if (ec != std::errc()) fail(first, "expected a number (such as -0.5 or 1e3), found '" + shown + "'");
    if (stop != item.size()) {
      fail(first + stop, "unexpected '" + std::string(1, item[stop]) + "' in the number '" + shown + "'");
    }
    if (!std::isfinite(value)) fail(first, "a number must be finite, found '" + shown + "'");
    values.push_back(value);
    columns.push_back(static_cast<int>(first) + 1);
    if (end == text.size()) break;
    start = end + 1;
  }
  RealList out;
  out.values = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  out.columns = std::move(columns);
  return out;
}

}  // namespace stabilis::model
