// CDL lexer: see lexer.hpp.
#include "mforge/cdlgen/lexer.hpp"

#include <array>
#include <bit>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

namespace mforge::cdl {
namespace {

// Declaration keywords: matched without regard to case (MissionLab's files spell `deftype`, `instbp`).
constexpr std::array<const char*, 20> kDeclKeywords = {
    "defNamedValue", "defIBP", "defOBP", "defRBP", "defSensor", "defActuator", "defRobot",
    "defArch", "bindArch", "defType", "defOp", "defAgent", "instAgent", "instGroup",
    "instRobot", "instSensor", "instActuator", "instBP", "instOp", "DisplayAs"};
// Everything else is case-sensitive (`GoTo` is an agent, `goto` a keyword).
constexpr std::array<const char*, 21> kExactKeywords = {
    "from", "list", "if", "goto", "FSAstyle", "RLstyle", "SELECTstyle", "MDLstyle", "sensor",
    "actuator", "binds", "const", "CheckBox", "RadioBox", "SliderBar", "TwoPoints",
    "TwoWorldPoints", "TypeInBox", "TypeInNum", "MinMaxNum", "MinMaxText"};

// For each word length, the keywords of that length: bit i for kDeclKeywords[i], bit 20 + i for
// kExactKeywords[i] (the lookup order). Most identifiers match no keyword's length, or only a few.
constexpr std::size_t kMaxKeywordLength = 15;
constexpr std::array<std::uint64_t, kMaxKeywordLength + 1> kByLength = [] {
  std::array<std::uint64_t, kMaxKeywordLength + 1> out{};
  for (std::size_t i = 0; i < kDeclKeywords.size(); ++i)
    out[std::char_traits<char>::length(kDeclKeywords[i])] |= std::uint64_t{1} << i;
  for (std::size_t i = 0; i < kExactKeywords.size(); ++i)
    out[std::char_traits<char>::length(kExactKeywords[i])] |= std::uint64_t{1} << (kDeclKeywords.size() + i);
  return out;
}();

// `b` of length `a.size()`, without regard to case.
bool equalsNoCase(std::string_view a, const char* b) {
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

bool identStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool identChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

bool plainSpace(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// One pass over the text. Line/column bookkeeping is MissionLab's: a column per byte, `#` starts a
// cpp line only while nothing but ' ', '\t', '\r' precedes it on its line. The hot loops (spaces,
// words, numbers, line comments, labels, initializers) work on locals and update the position once.
class Lexer {
 public:
  Lexer(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    // About one token per 5 bytes in cfgedit's output: reserve once instead of regrowing (and
    // moving every token) a dozen times on a large mission.
    out.reserve(text_.size() / 4 + 16);
    while (true) {
      Token& t = out.emplace_back();
      next(t);
      if (t.kind == Tok::kEnd) return out;
    }
  }

  // Fills `t` (a default-constructed token) with the next token; kEnd at the end of the text.
  void next(Token& t) {
    skipSpace();
    t.where.file = file_;
    t.where.line = line_;
    t.where.col = col_;
    if (pos_ >= text_.size()) {
      t.kind = Tok::kEnd;
      return;
    }
    char c = text_[pos_];
    if (c == '{') {
      t.kind = Tok::kInit;
      delimited('{', '}', "initializer", t.text);
    } else if (c == '|') {
      t.kind = Tok::kLabel;
      delimited('|', '|', "label", t.text);
    } else if (c == '"') {
      t.kind = Tok::kString;
      t.text = quoted();
    } else if (c == '%') {
      advance();
      if (pos_ >= text_.size() || !identStart(text_[pos_]))
        throw InputError{badInput(t.where, "expected a parameter name after '%'")};
      t.kind = Tok::kPercent;
      t.text.assign(word());
    } else if (c == '$') {
      advance();
      if (pos_ >= text_.size() || !identChar(text_[pos_]))
        throw InputError{badInput(t.where, "expected a name after '$'")};
      std::string_view w = word();
      t.kind = Tok::kIdent;
      t.text.reserve(w.size() + 1);
      t.text += '$';
      t.text += w;
    } else if (identStart(c)) {
      std::string_view w = word();
      if (const char* kw = keywordSpelling(w)) {
        t.kind = Tok::kKeyword;
        t.text = kw;
      } else {
        t.kind = Tok::kIdent;
        t.text.assign(w);
      }
    } else if (std::isdigit(static_cast<unsigned char>(c)) ||
               ((c == '-' || c == '+' || c == '.') && pos_ + 1 < text_.size() &&
                (std::isdigit(static_cast<unsigned char>(text_[pos_ + 1])) ||
                 (text_[pos_ + 1] == '.' && c != '.')))) {
      t.kind = Tok::kNumber;
      t.text.assign(number());
    } else if (std::strchr("()[]<>,;=^:.", c) != nullptr) {  // strchr matches '\0' too
      advance();
      t.kind = Tok::kPunct;
      t.text.assign(1, c);
    } else {
      std::string shown = std::isprint(static_cast<unsigned char>(c)) ? std::string(1, c)
                                                                     : "\\x" + hex(c);
      throw InputError{badInput(t.where, "unexpected character '" + shown + "'")};
    }
  }

 private:
  static std::string hex(char c) {
    const char* digits = "0123456789abcdef";
    unsigned char u = static_cast<unsigned char>(c);
    return {digits[u >> 4], digits[u & 15]};
  }

  SourceLocation loc() const { return SourceLocation{file_, line_, col_}; }

  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      col_ = 1;
      at_line_start_ = true;
    } else {
      ++col_;
      if (!plainSpace(text_[pos_])) at_line_start_ = false;
    }
    ++pos_;
  }

  // Moves over [pos_, end), which holds no '\n' and at least one byte that is not a plain space.
  void skipLineChars(std::size_t end) {
    col_ += static_cast<int>(end - pos_);
    pos_ = end;
    at_line_start_ = false;
  }

  // The end of the line that `from` is on (the position of its '\n', or the end of the text).
  std::size_t lineEnd(std::size_t from) const {
    std::size_t nl = text_.find('\n', from);
    return nl == std::string_view::npos ? text_.size() : nl;
  }

  void skipSpace() {
    const char* p = text_.data();
    const std::size_t n = text_.size();
    while (pos_ < n) {
      char c = p[pos_];
      if (plainSpace(c)) {
        std::size_t i = pos_ + 1;
        while (i < n && plainSpace(p[i])) ++i;
        col_ += static_cast<int>(i - pos_);
        pos_ = i;
      } else if (c == '\n') {
        ++line_;
        col_ = 1;
        at_line_start_ = true;
        ++pos_;
      } else if (c == '\f' || c == '\v') {
        advance();
      } else if (c == '#' && at_line_start_) {
        // C preprocessor marker (MissionLab ran cpp first): ignore the whole line.
        skipLineChars(lineEnd(pos_));
      } else if (c == '/' && pos_ + 1 < n && p[pos_ + 1] == '/') {
        skipLineChars(lineEnd(pos_));
      } else if (c == '/' && pos_ + 1 < n && p[pos_ + 1] == '*') {
        SourceLocation start = loc();
        advance();
        advance();
        while (pos_ + 1 < n && !(p[pos_] == '*' && p[pos_ + 1] == '/')) advance();
        if (pos_ + 1 >= n) throw InputError{badInput(start, "unterminated comment")};
        advance();
        advance();
        at_line_start_ = false;
      } else {
        return;
      }
    }
  }

  // A name at pos_ (at least one identifier character there); the view is into the text.
  std::string_view word() {
    const char* p = text_.data();
    const std::size_t n = text_.size();
    std::size_t start = pos_;
    std::size_t i = pos_;
    // cfgedit builds robot names from file names, so '-' may occur inside a name (`sample-3dRobot1`).
    while (i < n && (identChar(p[i]) || (p[i] == '-' && i + 1 < n && identChar(p[i + 1])))) ++i;
    // A trailing '*' marks a name hidden from cfgedit's menus (`SurveyRoom*:[`); `*/` is a comment end.
    if (i < n && p[i] == '*' && !(i + 1 < n && p[i + 1] == '/')) ++i;
    if (i > start) skipLineChars(i);
    return text_.substr(start, i - start);
  }

  std::string_view number() {
    const char* p = text_.data();
    const std::size_t n = text_.size();
    auto digit = [&](std::size_t i) { return std::isdigit(static_cast<unsigned char>(p[i])) != 0; };
    std::size_t start = pos_;
    std::size_t i = pos_;
    if (p[i] == '-' || p[i] == '+') ++i;
    while (i < n && (digit(i) || p[i] == '.')) ++i;
    if (i < n && (p[i] == 'e' || p[i] == 'E') && i + 1 < n && (digit(i + 1) || p[i + 1] == '-' || p[i + 1] == '+')) {
      ++i;
      if (p[i] == '-' || p[i] == '+') ++i;
      while (i < n && digit(i)) ++i;
    }
    if (i > start) skipLineChars(i);
    return text_.substr(start, i - start);
  }

  // Text between `open` and `close` into `body`; double-quoted strings inside may contain `close`.
  void delimited(char open, char close, const char* what, std::string& body) {
    const int start_line = line_;
    const int start_col = col_;
    advance();
    const char* p = text_.data();
    const std::size_t n = text_.size();
    const std::size_t begin = pos_;
    std::size_t i = pos_;
    int line = line_;
    int col = col_;
    bool at_line_start = at_line_start_;
    bool in_string = false;
    for (; i < n; ++i) {
      char c = p[i];
      if (open == '{' && c == '"') {
        in_string = !in_string;
      } else if (!in_string && c == close) {
        break;
      } else if (open == '{' && !in_string && c == '{') {
        pos_ = i;
        line_ = line;
        col_ = col;
        throw InputError{badInput(loc(), std::string("'{' inside an ") + what)};
      }
      if (c == '\n') {
        ++line;
        col = 1;
        at_line_start = true;
      } else {
        ++col;
        if (!plainSpace(c)) at_line_start = false;
      }
    }
    if (i >= n)
      throw InputError{badInput(SourceLocation{file_, start_line, start_col},
                                std::string("unterminated ") + what + " (missing '" + close + "')")};
    pos_ = i;
    line_ = line;
    col_ = col;
    at_line_start_ = at_line_start;
    body.assign(p + begin, i - begin);
    advance();
  }

  std::string quoted() {
    SourceLocation start = loc();
    advance();
    std::string out;
    while (pos_ < text_.size() && text_[pos_] != '"') {
      if (text_[pos_] == '\\' && pos_ + 1 < text_.size()) {
        advance();
        char e = text_[pos_];
        out += e == 'n' ? '\n' : e == 't' ? '\t' : e;
        advance();
        continue;
      }
      out += text_[pos_];
      advance();
    }
    if (pos_ >= text_.size()) throw InputError{badInput(start, "unterminated string")};
    advance();
    return out;
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int col_ = 1;
  bool at_line_start_ = true;
};

}  // namespace

const char* keywordSpelling(std::string_view word) {
  if (word.size() > kMaxKeywordLength) return nullptr;
  for (std::uint64_t m = kByLength[word.size()]; m != 0; m &= m - 1) {
    auto i = static_cast<std::size_t>(std::countr_zero(m));
    if (i < kDeclKeywords.size()) {
      if (equalsNoCase(word, kDeclKeywords[i])) return kDeclKeywords[i];
    } else if (const char* k = kExactKeywords[i - kDeclKeywords.size()];
               std::memcmp(word.data(), k, word.size()) == 0) {
      return k;
    }
  }
  return nullptr;
}

Expected<std::vector<Token>> lex(std::string_view text, const std::string& file) {
  try {
    return Lexer(text, file).run();
  } catch (const InputError& e) {
    return e.error;
  }
}

}  // namespace mforge::cdl
