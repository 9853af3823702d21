// Private helpers of the verifier: locating text in the mission source, and "did you mean".
#pragma once

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <initializer_list>
#include <utility>
#include <string>
#include <string_view>
#include <vector>

#include "mforge/runtime/mission.hpp"
#include "mforge/support/error.hpp"

namespace mforge::verify::detail {

// Line/column <-> byte offset over one source text (1-based lines and columns, as the lexer counts).
class SourceText {
 public:
  SourceText(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {
    starts_.push_back(0);
    for (std::size_t i = 0; i < text_.size(); ++i)
      if (text_[i] == '\n') starts_.push_back(i + 1);
  }
  bool empty() const { return text_.empty(); }
  const std::string& file() const { return file_; }
  std::string_view text() const { return text_; }

  // npos when the position is not in this text.
  std::size_t offset(const std::string& file, int line, int col) const {
    if (text_.empty() || file != file_ || line < 1 || static_cast<std::size_t>(line) > starts_.size() || col < 1)
      return std::string_view::npos;
    std::size_t off = starts_[static_cast<std::size_t>(line - 1)] + static_cast<std::size_t>(col - 1);
    return off <= text_.size() ? off : std::string_view::npos;
  }
  std::size_t offset(const runtime::SourcePos& p) const { return offset(p.file, p.line, p.col); }
  std::size_t offset(const SourceLocation& p) const { return offset(p.file, p.line, p.col); }

  SourceLocation location(std::size_t off) const {
    auto it = std::upper_bound(starts_.begin(), starts_.end(), off);
    std::size_t line = static_cast<std::size_t>(it - starts_.begin());
    return SourceLocation{file_, static_cast<int>(line), static_cast<int>(off - starts_[line - 1] + 1)};
  }

  // First occurrence of `needle` in [from, to) that is a whole word (not preceded or followed by an
  // identifier character), or npos.
  std::size_t findWord(std::string_view needle, std::size_t from, std::size_t to) const {
    if (from == std::string_view::npos) return from;
    to = std::min(to, text_.size());
    while (from < to) {
      std::size_t at = text_.find(needle, from);
      if (at == std::string_view::npos || at + needle.size() > to) return std::string_view::npos;
      bool before_ok = at == 0 || !ident(text_[at - 1]) || !ident(needle.front());
      std::size_t after = at + needle.size();
      bool after_ok = after >= text_.size() || !ident(text_[after]);
      if (before_ok && after_ok) return at;
      from = at + 1;
    }
    return std::string_view::npos;
  }

  // The first of `stops` found at or after `from` (end of text when none).
  std::size_t findAny(std::size_t from, std::initializer_list<std::string_view> stops) const {
    std::size_t best = text_.size();
    if (from == std::string_view::npos) return best;
    for (std::string_view s : stops) {
      std::size_t at = text_.find(s, from);
      if (at != std::string_view::npos) best = std::min(best, at);
    }
    return best;
  }

  static bool ident(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '$'; }

 private:
  std::string_view text_;
  std::string file_;
  std::vector<std::size_t> starts_;
};

inline std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      char x = static_cast<char>(std::tolower(static_cast<unsigned char>(a[i - 1])));
      char y = static_cast<char>(std::tolower(static_cast<unsigned char>(b[j - 1])));
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (x == y ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// The candidate closest to `name` by (case-insensitive) edit distance, if close enough to be a typo:
// at most max(2, |name| / 3) edits. "" when none.
inline std::string closest(const std::string& name, const std::vector<std::string>& candidates) {
  std::size_t limit = std::max<std::size_t>(2, name.size() / 3);
  std::string best;
  std::size_t best_d = limit + 1;
  for (const std::string& c : candidates) {
    if (c == name) continue;
    std::size_t d = editDistance(name, c);
    if (d < best_d || (d == best_d && c < best)) {
      best = c;
      best_d = d;
    }
  }
  return best_d <= limit ? best : std::string();
}

}  // namespace mforge::verify::detail
