// CDL lexer (MISSIONLAB.md §2): comments, cpp `#` lines, punctuation, keywords, `{...}` initializers
// kept as raw text, `|labels|`, `%name`, `$Name`. Identifier token kinds that depend on the symbol
// table (agent class, binding-point class, ...) are assigned by the parser, which owns the table.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "mforge/support/error.hpp"

namespace mforge::cdl {

enum class Tok {
  kEnd,
  kIdent,     // foo, $AN_12 (text keeps the '$')
  kPercent,   // %name (text without the '%')
  kNumber,    // 12, -3.5
  kInit,      // { ... } (text: between the braces)
  kLabel,     // | ... | (text: between the bars)
  kString,    // "..." (text: without quotes)
  kKeyword,   // text: canonical spelling ("instBP" for instbp)
  kPunct,     // ( ) [ ] < > , ; = ^ : .
};

struct Token {
  Tok kind = Tok::kEnd;
  std::string text;
  SourceLocation where;
  bool is(Tok k, std::string_view t) const { return kind == k && text == t; }
  bool punct(char c) const { return kind == Tok::kPunct && text.size() == 1 && text[0] == c; }
  bool keyword(std::string_view k) const { return kind == Tok::kKeyword && text == k; }
};

// Splits `text` (the contents of `file`) into tokens, ending with one kEnd token.
// Errors (unterminated comment, initializer, label or string; a stray character) come back as
// `file:line:col: error: ...`.
Expected<std::vector<Token>> lex(std::string_view text, const std::string& file);

// The canonical spelling of a CDL keyword, or nullptr when `word` is not one. Keywords are matched
// without regard to case (`instBP`/`instbp`, `defType`/`deftype` both occur in MissionLab's files).
const char* keywordSpelling(std::string_view word);

}  // namespace mforge::cdl
