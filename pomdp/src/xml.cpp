// The private XML reader behind the POMDPX importer (see xml.hpp). Iterative, so a deeply nested
// hostile file cannot overflow the stack; columns count bytes from 1.
#include "xml.hpp"

#include <cstdint>

#include <fmt/format.h>

#include "mforge/support/error.hpp"

namespace mforge::pomdp::xml {

const Attribute* Element::attribute(std::string_view attr_name) const {
  for (const auto& a : attributes)
    if (a.name == attr_name) return &a;
  return nullptr;
}

const Element* Element::child(std::string_view child_name) const {
  for (const auto& c : children)
    if (c.name == child_name) return &c;
  return nullptr;
}

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool isNameStart(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':' ||
         static_cast<unsigned char>(c) >= 0x80;
}
bool isNameChar(char c) { return isNameStart(c) || (c >= '0' && c <= '9') || c == '-' || c == '.'; }

void appendUtf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& filename) : text_(text), file_(filename) {}

  Element run() {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3, col_ = 4;  // UTF-8 byte order mark
    skipMisc();
    if (atEnd()) fail(here(), "no root element: the document is empty");
    if (peek() != '<') fail(here(), fmt::format("expected '<' to start the root element, got '{}'", peek()));
    std::vector<Element> stack;
    Element root;
    bool done = false;
    while (!done) {
      if (atEnd()) {
        if (stack.empty()) fail(here(), "no root element");
        const Element& open = stack.back();
        fail(here(), fmt::format("unexpected end of input: element <{}> opened at {}:{} is not closed", open.name,
                                 open.where.line, open.where.col));
      }
      if (peek() != '<') {
        if (stack.empty()) fail(here(), "text outside the root element");
        readText(stack.back());
        continue;
      }
      if (startsWith("<!--")) {
        skipComment();
      } else if (startsWith("<![CDATA[")) {
        if (stack.empty()) fail(here(), "CDATA outside the root element");
        readCdata(stack.back());
      } else if (startsWith("<?")) {
        skipProcessingInstruction();
      } else if (startsWith("</")) {
        Position at = here();
        advance(2);
        std::string name = readName();
        skipSpaces();
        expect('>', "'>' to end the end tag");
        if (stack.empty()) fail(at, fmt::format("end tag </{}> without a start tag", name));
        if (name != stack.back().name) {
          fail(at, fmt::format("end tag </{}> does not match <{}> opened at {}:{}", name, stack.back().name,
                               stack.back().where.line, stack.back().where.col));
        }
        Element finished = std::move(stack.back());
        stack.pop_back();
        if (stack.empty()) {
          root = std::move(finished);
          done = true;
        } else {
          stack.back().children.push_back(std::move(finished));
        }
      } else if (startsWith("<!")) {
        fail(here(), "unexpected markup declaration inside an element");
      } else {
        bool self_closing = false;
        Element e = readStartTag(self_closing);
        if (self_closing) {
          if (stack.empty()) {
            root = std::move(e);
            done = true;
          } else {
            stack.back().children.push_back(std::move(e));
          }
        } else {
          stack.push_back(std::move(e));
        }
      }
    }
    skipMisc();
    if (!atEnd()) fail(here(), "content after the root element");
    return root;
  }

 private:
  bool atEnd() const { return pos_ >= text_.size(); }
  char peek() const { return text_[pos_]; }
  bool startsWith(std::string_view s) const { return text_.substr(pos_, s.size()) == s; }
  Position here() const { return Position{line_, col_}; }

  void advance(std::size_t n = 1) {
    for (std::size_t i = 0; i < n && pos_ < text_.size(); ++i, ++pos_) {
      if (text_[pos_] == '\n') {
        ++line_;
        col_ = 1;
      } else {
        ++col_;
      }
    }
  }

  [[noreturn]] void fail(Position at, std::string message) const {
    throw InputError{badInput(SourceLocation{file_, at.line, at.col}, std::move(message))};
  }

  void expect(char c, const char* what) {
    if (atEnd()) fail(here(), fmt::format("unexpected end of input, expected {}", what));
    if (peek() != c) fail(here(), fmt::format("expected {}, got '{}'", what, peek()));
    advance();
  }

  void skipSpaces() {
    while (!atEnd() && isSpace(peek())) advance();
  }

  // Whitespace, comments, processing instructions and a DOCTYPE: what may surround the root.
  void skipMisc() {
    for (;;) {
      skipSpaces();
      if (startsWith("<!--")) {
        skipComment();
      } else if (startsWith("<?")) {
        skipProcessingInstruction();
      } else if (startsWith("<!DOCTYPE")) {
        skipDoctype();
      } else {
        return;
      }
    }
  }

  void skipUntil(std::string_view terminator, Position opened, const char* what) {
    std::size_t end = text_.find(terminator, pos_);
    if (end == std::string_view::npos) {
      advance(text_.size() - pos_);
      fail(here(), fmt::format("unexpected end of input: {} opened at {}:{} is not closed", what, opened.line,
                               opened.col));
    }
    advance(end + terminator.size() - pos_);
  }

  void skipComment() {
    Position at = here();
    advance(4);
    skipUntil("-->", at, "comment");
  }

  void skipProcessingInstruction() {
    Position at = here();
    advance(2);
    skipUntil("?>", at, "processing instruction");
  }

  void skipDoctype() {
    Position at = here();
    int depth = 0;
    while (!atEnd()) {
      char c = peek();
      advance();
      if (c == '[') ++depth;
      if (c == ']') --depth;
      if (c == '>' && depth <= 0) return;
    }
    fail(here(), fmt::format("unexpected end of input: DOCTYPE opened at {}:{} is not closed", at.line, at.col));
  }

  std::string readName() {
    if (atEnd()) fail(here(), "unexpected end of input, expected a name");
    if (!isNameStart(peek())) fail(here(), fmt::format("expected a name, got '{}'", peek()));
    std::size_t start = pos_;
    while (!atEnd() && isNameChar(peek())) advance();
    return std::string(text_.substr(start, pos_ - start));
  }

  // Decodes one entity or character reference starting at '&'.
  void readEntity(std::string& out) {
    Position at = here();
    std::size_t semi = text_.find(';', pos_);
    if (semi == std::string_view::npos || semi - pos_ > 12) fail(at, "'&' does not start an entity reference");
    std::string_view ent = text_.substr(pos_ + 1, semi - pos_ - 1);
    if (ent == "lt") out += '<';
    else if (ent == "gt") out += '>';
    else if (ent == "amp") out += '&';
    else if (ent == "quot") out += '"';
    else if (ent == "apos") out += '\'';
    else if (ent.size() >= 2 && ent[0] == '#') {
      std::uint32_t cp = 0;
      bool hex = ent[1] == 'x' || ent[1] == 'X';
      std::string_view digits = ent.substr(hex ? 2 : 1);
      if (digits.empty()) fail(at, fmt::format("bad character reference '&{};'", ent));
      for (char c : digits) {
        int d = -1;
        if (c >= '0' && c <= '9') d = c - '0';
        else if (hex && c >= 'a' && c <= 'f') d = c - 'a' + 10;
        else if (hex && c >= 'A' && c <= 'F') d = c - 'A' + 10;
        if (d < 0) fail(at, fmt::format("bad character reference '&{};'", ent));
        cp = cp * (hex ? 16 : 10) + static_cast<std::uint32_t>(d);
        if (cp > 0x10FFFF) fail(at, fmt::format("character reference '&{};' is out of range", ent));
      }
      appendUtf8(out, cp);
    } else {
      fail(at, fmt::format("unknown entity '&{};'", ent));
    }
    advance(semi + 1 - pos_);
  }

  void readText(Element& e) {
    if (e.text.empty()) e.text_where = here();
    while (!atEnd() && peek() != '<') {
      if (peek() == '&') {
        readEntity(e.text);
      } else {
        e.text += peek();
        advance();
      }
    }
  }

  void readCdata(Element& e) {
    Position at = here();
    advance(9);
    if (e.text.empty()) e.text_where = here();
    std::size_t end = text_.find("]]>", pos_);
    if (end == std::string_view::npos) {
      advance(text_.size() - pos_);
      fail(here(), fmt::format("unexpected end of input: CDATA section opened at {}:{} is not closed", at.line,
                               at.col));
    }
    e.text.append(text_.substr(pos_, end - pos_));
    advance(end + 3 - pos_);
  }

  Element readStartTag(bool& self_closing) {
    Element e;
    e.where = here();
    advance();  // '<'
    e.name = readName();
    for (;;) {
      bool had_space = !atEnd() && isSpace(peek());
      skipSpaces();
      if (atEnd()) fail(here(), fmt::format("unexpected end of input inside the start tag <{}>", e.name));
      if (peek() == '>') {
        advance();
        break;
      }
      if (startsWith("/>")) {
        advance(2);
        self_closing = true;
        break;
      }
      if (!had_space) fail(here(), fmt::format("expected whitespace, '>' or '/>' in <{}>, got '{}'", e.name, peek()));
      Attribute a;
      a.where = here();
      a.name = readName();
      for (const auto& other : e.attributes)
        if (other.name == a.name) fail(a.where, fmt::format("duplicate attribute '{}'", a.name));
      skipSpaces();
      expect('=', "'=' after the attribute name");
      skipSpaces();
      if (atEnd()) fail(here(), "unexpected end of input, expected a quoted attribute value");
      char quote = peek();
      if (quote != '"' && quote != '\'') fail(here(), "attribute values must be quoted");
      Position value_at = here();
      advance();
      while (!atEnd() && peek() != quote) {
        if (peek() == '<') fail(here(), "'<' in an attribute value");
        if (peek() == '&') {
          readEntity(a.value);
        } else {
          a.value += peek();
          advance();
        }
      }
      if (atEnd()) {
        fail(here(), fmt::format("unexpected end of input: attribute value opened at {}:{} is not closed",
                                 value_at.line, value_at.col));
      }
      advance();  // closing quote
      e.attributes.push_back(std::move(a));
    }
    e.text_where = here();
    return e;
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int col_ = 1;
};

}  // namespace

Element parse(std::string_view text, const std::string& filename) { return Parser(text, filename).run(); }

}  // namespace mforge::pomdp::xml
