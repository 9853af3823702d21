// JSON documents with file:line:col errors (json.hpp).
#include "mforge/support/json.hpp"

namespace mforge {

SourceLocation locationOfOffset(std::string_view text, std::size_t offset, const std::string& file) {
  int line = 1, col = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return SourceLocation{file, line, col};
}

namespace {

// A forward-only scanner over JSON text that skips values without building them. It never reads
// past the end and never recurses (containers are skipped by counting brackets), so any text and
// any nesting depth are safe.
class JsonScanner {
 public:
  explicit JsonScanner(std::string_view text) : t_(text) {}

  static bool blank(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  std::size_t skipBlanks(std::size_t i) const {
    while (i < t_.size() && blank(t_[i])) ++i;
    return i;
  }
  char at(std::size_t i) const { return i < t_.size() ? t_[i] : '\0'; }

  // The index just past the string that opens at `i` (t_[i] == '"').
  std::size_t skipString(std::size_t i) const {
    for (++i; i < t_.size(); ++i) {
      if (t_[i] == '\\') ++i;
      else if (t_[i] == '"') return i + 1;
    }
    return t_.size();
  }

  // The index just past the value that starts at `i`.
  std::size_t skipValue(std::size_t i) const {
    if (at(i) == '"') return skipString(i);
    if (at(i) == '{' || at(i) == '[') {
      std::size_t depth = 0;
      while (i < t_.size()) {
        char c = t_[i];
        if (c == '"') {
          i = skipString(i);
          continue;
        }
        if (c == '{' || c == '[') ++depth;
        if ((c == '}' || c == ']') && --depth == 0) return i + 1;
        ++i;
      }
      return i;
    }
    while (i < t_.size() && t_[i] != ',' && t_[i] != '}' && t_[i] != ']' && !blank(t_[i])) ++i;
    return i;
  }

  // The start of member `key`'s value in the object that opens at `i` (its last occurrence), or npos.
  std::size_t member(std::size_t i, std::string_view key) const {
    std::size_t found = std::string_view::npos;
    i = skipBlanks(i + 1);
    while (at(i) == '"') {
      std::size_t end = skipString(i);
      bool match = end >= i + 2 && t_.substr(i + 1, end - i - 2) == key;
      i = skipBlanks(end);
      if (at(i) != ':') break;
      i = skipBlanks(i + 1);
      if (match) found = i;
      i = skipBlanks(skipValue(i));
      if (at(i) != ',') break;
      i = skipBlanks(i + 1);
    }
    return found;
  }

  // The start of element `index` of the array that opens at `i`, or npos.
  std::size_t element(std::size_t i, std::size_t index) const {
    i = skipBlanks(i + 1);
    if (at(i) == ']') return std::string_view::npos;
    for (std::size_t k = 0; i < t_.size(); ++k) {
      if (k == index) return i;
      i = skipBlanks(skipValue(i));
      if (at(i) != ',') break;
      i = skipBlanks(i + 1);
    }
    return std::string_view::npos;
  }

 private:
  std::string_view t_;
};

// nlohmann's what() is "[json.exception.KIND.N] detail"; the detail, without "parse error at line
// L, column C: " (we give the location ourselves).
std::string detailOf(const std::exception& e) {
  std::string what = e.what();
  if (auto bracket = what.find("] "); bracket != std::string::npos) what = what.substr(bracket + 2);
  if (what.rfind("parse error", 0) == 0)
    if (auto colon = what.find(": "); colon != std::string::npos) what = what.substr(colon + 2);
  return what;
}

}  // namespace

SourceLocation locationOfJsonPath(std::string_view text, std::string_view path, const std::string& file) {
  const JsonScanner scan(text);
  std::size_t here = scan.skipBlanks(text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0);
  if (path == "(root)") path = {};
  std::size_t p = 0;
  while (p < path.size()) {
    std::size_t next = std::string_view::npos;
    if (path[p] == '[') {
      std::size_t close = path.find(']', p);
      if (close == std::string_view::npos || scan.at(here) != '[') break;
      std::size_t index = 0;
      bool digits = close > p + 1;
      for (std::size_t k = p + 1; k < close && digits; ++k) {
        digits = path[k] >= '0' && path[k] <= '9' && index < (std::size_t{1} << 40);
        index = index * 10 + static_cast<std::size_t>(path[k] - '0');
      }
      if (!digits) break;
      next = scan.element(here, index);
      p = close + 1;
    } else {
      if (path[p] == '.') ++p;
      std::size_t end = path.find_first_of(".[", p);
      if (end == std::string_view::npos) end = path.size();
      if (end == p || scan.at(here) != '{') break;
      next = scan.member(here, path.substr(p, end - p));
      p = end;
    }
    if (next == std::string_view::npos) break;
    here = next;
  }
  return locationOfOffset(text, here, file);
}

Expected<nlohmann::json> parseJsonDocument(std::string_view text, const std::string& file) {
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based: the byte at which parsing stopped.
    return Error{ErrorCode::kBadInput, "invalid JSON: " + detailOf(e),
                 locationOfOffset(text, e.byte > 0 ? e.byte - 1 : 0, file)};
  } catch (const nlohmann::json::exception& e) {
    // "number overflow parsing '1e99999'": point at the first occurrence of that text.
    std::string detail = detailOf(e);
    std::size_t at = std::string_view::npos;
    if (auto open = detail.find('\''), close = detail.rfind('\''); open != std::string::npos && close > open)
      at = text.find(detail.substr(open + 1, close - open - 1));
    return Error{ErrorCode::kBadInput, "invalid JSON: " + detail,
                 at == std::string_view::npos ? SourceLocation{file, 1, 1} : locationOfOffset(text, at, file)};
  }
}

}  // namespace mforge
