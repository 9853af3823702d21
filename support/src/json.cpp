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
