// CDL lexer: see lexer.hpp.
#include "mforge/cdlgen/lexer.hpp"

#include <array>
#include <cctype>
#include <cstring>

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

bool equalsNoCase(std::string_view a, const char* b) {
  std::size_t n = std::strlen(b);
  if (a.size() != n) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

bool identStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool identChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

class Lexer {
 public:
  Lexer(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    while (true) {
      skipSpace();
      SourceLocation here = loc();
      if (pos_ >= text_.size()) {
        out.push_back(Token{Tok::kEnd, "", here});
        return out;
      }
      char c = text_[pos_];
      if (c == '{') {
        out.push_back(Token{Tok::kInit, delimited('{', '}', "initializer"), here});
      } else if (c == '|') {
        out.push_back(Token{Tok::kLabel, delimited('|', '|', "label"), here});
      } else if (c == '"') {
        out.push_back(Token{Tok::kString, quoted(), here});
      } else if (c == '%') {
        advance();
        if (pos_ >= text_.size() || !identStart(text_[pos_]))
          throw InputError{badInput(here, "expected a parameter name after '%'")};
        out.push_back(Token{Tok::kPercent, word(), here});
      } else if (c == '$') {
        advance();
        if (pos_ >= text_.size() || !identChar(text_[pos_]))
          throw InputError{badInput(here, "expected a name after '$'")};
        out.push_back(Token{Tok::kIdent, "$" + word(), here});
      } else if (identStart(c)) {
        std::string w = word();
        if (const char* kw = keywordSpelling(w)) out.push_back(Token{Tok::kKeyword, kw, here});
        else out.push_back(Token{Tok::kIdent, std::move(w), here});
      } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                 ((c == '-' || c == '+' || c == '.') && pos_ + 1 < text_.size() &&
                  (std::isdigit(static_cast<unsigned char>(text_[pos_ + 1])) ||
                   (text_[pos_ + 1] == '.' && c != '.')))) {
        out.push_back(Token{Tok::kNumber, number(), here});
      } else if (std::strchr("()[]<>,;=^:.", c) != nullptr) {
        advance();
        out.push_back(Token{Tok::kPunct, std::string(1, c), here});
      } else {
        std::string shown = std::isprint(static_cast<unsigned char>(c)) ? std::string(1, c)
                                                                       : "\\x" + hex(c);
        throw InputError{badInput(here, "unexpected character '" + shown + "'")};
      }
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
      if (text_[pos_] != ' ' && text_[pos_] != '\t' && text_[pos_] != '\r') at_line_start_ = false;
    }
    ++pos_;
  }

  void skipSpace() {
    while (pos_ < text_.size()) {
      char c = text_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
        advance();
      } else if (c == '#' && at_line_start_) {
        // C preprocessor marker (MissionLab ran cpp first): ignore the whole line.
        while (pos_ < text_.size() && text_[pos_] != '\n') advance();
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/') {
        while (pos_ < text_.size() && text_[pos_] != '\n') advance();
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
        SourceLocation start = loc();
        advance();
        advance();
        while (pos_ + 1 < text_.size() && !(text_[pos_] == '*' && text_[pos_ + 1] == '/')) advance();
        if (pos_ + 1 >= text_.size()) throw InputError{badInput(start, "unterminated comment")};
        advance();
        advance();
        at_line_start_ = false;
      } else {
        return;
      }
    }
  }

  std::string word() {
    std::size_t start = pos_;
    // cfgedit builds robot names from file names, so '-' may occur inside a name (`sample-3dRobot1`).
    while (pos_ < text_.size() &&
           (identChar(text_[pos_]) ||
            (text_[pos_] == '-' && pos_ + 1 < text_.size() && identChar(text_[pos_ + 1]))))
      advance();
    // A trailing '*' marks a name hidden from cfgedit's menus (`SurveyRoom*:[`); `*/` is a comment end.
    if (pos_ < text_.size() && text_[pos_] == '*' && !(pos_ + 1 < text_.size() && text_[pos_ + 1] == '/')) advance();
    return std::string(text_.substr(start, pos_ - start));
  }

  std::string number() {
    std::size_t start = pos_;
    if (text_[pos_] == '-' || text_[pos_] == '+') advance();
    while (pos_ < text_.size() &&
           (std::isdigit(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '.'))
      advance();
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E') && pos_ + 1 < text_.size() &&
        (std::isdigit(static_cast<unsigned char>(text_[pos_ + 1])) || text_[pos_ + 1] == '-' ||
         text_[pos_ + 1] == '+')) {
      advance();
      if (text_[pos_] == '-' || text_[pos_] == '+') advance();
      while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) advance();
    }
    return std::string(text_.substr(start, pos_ - start));
  }

  // Text between `open` and `close`; double-quoted strings inside may contain `close`.
  std::string delimited(char open, char close, const char* what) {
    SourceLocation start = loc();
    advance();
    std::size_t begin = pos_;
    bool in_string = false;
    while (pos_ < text_.size()) {
      char c = text_[pos_];
      if (open == '{' && c == '"') in_string = !in_string;
      else if (!in_string && c == close) break;
      else if (open == '{' && !in_string && c == '{')
        throw InputError{badInput(loc(), std::string("'{' inside an ") + what)};
      advance();
    }
    if (pos_ >= text_.size())
      throw InputError{badInput(start, std::string("unterminated ") + what + " (missing '" + close + "')")};
    std::string body(text_.substr(begin, pos_ - begin));
    advance();
    return body;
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
  for (const char* k : kDeclKeywords)
    if (equalsNoCase(word, k)) return k;
  for (const char* k : kExactKeywords)
    if (word == k) return k;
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
