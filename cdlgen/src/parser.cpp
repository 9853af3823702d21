// CDL parser: see parser.hpp. Recursive descent over the token list; MissionLab's grammar
// (MISSIONLAB.md §3) with its symbol-table-dependent identifiers resolved through SymbolTable.
#include "mforge/cdlgen/parser.hpp"

#include <cctype>
#include <string>
#include <utility>

#include "mforge/cdlgen/lexer.hpp"

namespace mforge::cdl {

std::string Warning::str() const {
  std::string w = where.str();
  return (w.empty() ? "" : w + ": ") + "warning: " + message;
}

const char* toString(Statement::Kind kind) {
  using K = Statement::Kind;
  switch (kind) {
    case K::kBindArch: return "bindArch";
    case K::kDefType: return "defType";
    case K::kDefArch: return "defArch";
    case K::kDefOp: return "defOp";
    case K::kDefAgent: return "defAgent";
    case K::kDefIBP: return "defIBP";
    case K::kDefOBP: return "defOBP";
    case K::kDefRBP: return "defRBP";
    case K::kDefSensor: return "defSensor";
    case K::kDefActuator: return "defActuator";
    case K::kDefRobot: return "defRobot";
    case K::kDefNamedValue: return "defNamedValue";
    case K::kInstGroup: return "instGroup";
    case K::kInstBP: return "instBP";
    case K::kInstAgent: return "instAgent";
    case K::kInstRobot: return "instRobot";
    case K::kInstSensor: return "instSensor";
    case K::kInstActuator: return "instActuator";
    case K::kInstOp: return "instOp";
    case K::kAgent: return "agent";
  }
  return "?";
}

namespace {

using K = Statement::Kind;

std::string describe(const Token& t) {
  switch (t.kind) {
    case Tok::kEnd: return "end of file";
    case Tok::kIdent: return "'" + t.text + "'";
    case Tok::kPercent: return "'%" + t.text + "'";
    case Tok::kNumber: return "number " + t.text;
    case Tok::kInit: return "initializer {" + (t.text.size() > 20 ? t.text.substr(0, 20) + "..." : t.text) + "}";
    case Tok::kLabel: return "label |" + (t.text.size() > 20 ? t.text.substr(0, 20) + "..." : t.text) + "|";
    case Tok::kString: return "string";
    case Tok::kKeyword: return "keyword '" + t.text + "'";
    case Tok::kPunct: return "'" + t.text + "'";
  }
  return "token";
}

class Parser {
 public:
  Parser(std::vector<Token> tokens, std::string path, SymbolTable& symbols, std::vector<Warning>* warnings,
         const ParseOptions& options)
      : toks_(std::move(tokens)), path_(std::move(path)), sym_(symbols), warnings_(warnings), opt_(options) {}

  File run() {
    File file;
    file.path = path_;
    while (peek().kind != Tok::kEnd) {
      if (peek().punct(';')) { next(); continue; }  // stray ';' between statements
      file.statements.push_back(statement());
    }
    return file;
  }

 private:
  // ---- token helpers -------------------------------------------------------------------------
  const Token& peek(std::size_t ahead = 0) const {
    std::size_t i = pos_ + ahead;
    return i < toks_.size() ? toks_[i] : toks_.back();
  }
  const Token& next() {
    const Token& t = peek();
    if (pos_ < toks_.size() - 1) ++pos_;
    return t;
  }
  [[noreturn]] void fail(const SourceLocation& where, const std::string& message) const {
    throw InputError{badInput(where, message)};
  }
  [[noreturn]] void expected(const std::string& what) const {
    fail(peek().where, "expected " + what + ", found " + describe(peek()));
  }
  void expectPunct(char c, const char* context = nullptr) {
    if (!peek().punct(c)) expected(std::string("'") + c + "'" + (context ? std::string(" ") + context : ""));
    next();
  }
  bool acceptPunct(char c) {
    if (!peek().punct(c)) return false;
    next();
    return true;
  }
  std::string ident(const std::string& what) {
    if (peek().kind != Tok::kIdent) expected(what);
    return next().text;
  }
  void warn(const SourceLocation& where, std::string message) {
    if (warnings_) warnings_->push_back(Warning{where, std::move(message)});
  }

  // ARCH := NAME { '.' NAME }
  std::string archName() {
    std::string a = ident("an architecture name");
    while (peek().punct('.') && peek(1).kind == Tok::kIdent) {
      next();
      a += "." + next().text;
    }
    return a;
  }

  // Optional `[ARCH]` after a def keyword.
  std::string optArch() {
    if (!peek().punct('[')) return arch_in_force();
    next();
    std::string a = archName();
    expectPunct(']', "after the architecture");
    return a;
  }
  std::string arch_in_force() const { return sym_.arch(); }

  Gui optGui() {
    Gui g;
    if (!peek().punct('<')) return g;
    next();
    g.present = true;
    g.x = intToken("the x of a <x,y> position");
    expectPunct(',', "in a <x,y> position");
    g.y = intToken("the y of a <x,y> position");
    expectPunct('>', "closing a <x,y> position");
    return g;
  }
  int intToken(const char* what) {
    if (peek().kind != Tok::kNumber) expected(what);
    const Token& t = next();
    double v = 0.0;
    std::size_t i = 0;
    bool neg = false;
    if (i < t.text.size() && (t.text[i] == '-' || t.text[i] == '+')) neg = t.text[i++] == '-';
    for (; i < t.text.size() && t.text[i] >= '0' && t.text[i] <= '9'; ++i) {
      v = v * 10 + (t.text[i] - '0');
      if (v > 1e9) fail(t.where, "position coordinate out of range");
    }
    return static_cast<int>(neg ? -v : v);
  }
  bool optLabel(std::string& out) {
    if (peek().kind != Tok::kLabel) return false;
    out = next().text;
    return true;
  }

  // ---- statements ----------------------------------------------------------------------------
  Statement statement() {
    const Token& t = peek();
    if (t.kind == Tok::kKeyword) {
      const std::string& k = t.text;
      if (k == "bindArch") return bindArch();
      if (k == "defType") return defType();
      if (k == "defOp") return defClass(K::kDefOp);
      if (k == "defAgent") return defClass(K::kDefAgent);
      if (k == "defSensor") return defClass(K::kDefSensor);
      if (k == "defActuator") return defClass(K::kDefActuator);
      if (k == "defIBP") return defClass(K::kDefIBP);
      if (k == "defOBP") return defClass(K::kDefOBP);
      if (k == "defRBP") return defClass(K::kDefRBP);
      if (k == "defRobot") return defClass(K::kDefRobot);
      if (k == "defArch") return skipped(K::kDefArch);
      if (k == "defNamedValue") return skipped(K::kDefNamedValue);
      if (k == "instGroup") return inst(K::kInstGroup);
      if (k == "instBP") return inst(K::kInstBP);
      if (k == "instAgent") return inst(K::kInstAgent);
      if (k == "instRobot") return inst(K::kInstRobot);
      if (k == "instSensor") return inst(K::kInstSensor);
      if (k == "instActuator") return inst(K::kInstActuator);
      if (k == "instOp") return inst(K::kInstOp);
      fail(t.where, "unexpected keyword '" + k + "' at the start of a statement");
    }
    if (t.kind == Tok::kString)
      fail(t.where, "a string literal cannot start a statement (this looks like a C string holding CDL, "
                    "such as MissionLab's preload.cdl)");
    if (t.kind != Tok::kIdent && !t.punct('['))
      fail(t.where, "expected a declaration, an instance or an agent, found " + describe(t));
    Statement s;
    s.kind = K::kAgent;
    s.where = t.where;
    s.expr = expr(/*top_level=*/true);
    acceptPunct(';');
    if (s.expr.names.size() == 1 && (s.expr.kind == Expr::Kind::kGroup || s.expr.kind == Expr::Kind::kAgent)) {
      NamedDef d;
      d.name = s.expr.names[0];
      s.name = d.name;
      d.arch = sym_.arch();
      d.kind = K::kAgent;
      d.expr = s.expr;
      d.gui = s.expr.gui;
      d.has_label = s.expr.has_label;
      d.label = s.expr.label;
      d.library = sym_.library();
      d.where = s.where;
      sym_.addNamed(std::move(d));
    }
    return s;
  }

  Statement bindArch() {
    Statement s;
    s.kind = K::kBindArch;
    s.where = peek().where;
    s.keyword = next().text;
    s.arch = archName();
    expectPunct(';', "after bindArch");
    sym_.setArch(s.arch);
    return s;
  }

  Statement skipped(K kind) {
    Statement s;
    s.kind = kind;
    s.where = peek().where;
    s.keyword = next().text;
    while (!peek().punct(';')) {
      if (peek().kind == Tok::kEnd) fail(s.where, s.keyword + " is not terminated by ';'");
      next();
    }
    next();
    warn(s.where, s.keyword + " is accepted and ignored");
    return s;
  }

  // defType ['[' ARCH ']'] NAME [ DisplayAs STYLE ... ] ';'
  Statement defType() {
    Statement s;
    s.kind = K::kDefType;
    s.where = peek().where;
    s.keyword = next().text;
    s.arch = optArch();
    s.name = ident("a type name");
    if (peek().keyword("DisplayAs")) {
      next();
      if (peek().kind != Tok::kKeyword && peek().kind != Tok::kIdent) expected("a display style after DisplayAs");
      s.style = next().text;
      std::string rest;
      while (!peek().punct(';')) {
        const Token& t = peek();
        if (t.kind == Tok::kEnd) fail(s.where, "defType " + s.name + " is not terminated by ';'");
        if (t.kind == Tok::kKeyword && t.text.rfind("def", 0) == 0)
          fail(t.where, "expected ';' ending defType " + s.name + ", found " + describe(t));
        if (!rest.empty()) rest += ' ';
        rest += t.kind == Tok::kInit ? "{" + t.text + "}" : t.kind == Tok::kLabel ? "|" + t.text + "|" : t.text;
        next();
      }
      s.display = rest;
    }
    expectPunct(';', ("after defType " + s.name).c_str());
    sym_.addType(s.name, s.arch);
    return s;
  }

  // The def statements that declare a class with a parameter list.
  Statement defClass(K kind) {
    Statement s;
    s.kind = kind;
    s.where = peek().where;
    s.keyword = next().text;
    s.arch = optArch();
    if (peek().keyword("binds")) {
      next();
      s.binds = ident("the name after 'binds'");
    }
    if (kind != K::kDefRBP && kind != K::kDefRobot) s.type = ident("a result type");
    if (kind == K::kDefRBP && peek(1).kind == Tok::kIdent) s.type = ident("a result type");
    s.name = ident("the name being defined");
    if (kind == K::kDefOp) {
      if (peek().kind != Tok::kKeyword || peek().text.find("style") == std::string::npos)
        expected("a coordination style (FSAstyle, SELECTstyle, MDLstyle, RLstyle)");
      s.style = next().text;
    }
    s.has_label = optLabel(s.label);
    expectPunct('(', ("opening the parameters of " + s.name).c_str());
    if (!peek().punct(')')) {
      while (true) {
        s.params.push_back(param(kind == K::kDefRobot));
        if (acceptPunct(',')) continue;
        break;
      }
    }
    expectPunct(')', ("closing the parameters of " + s.name).c_str());
    expectPunct(';', ("after the definition of " + s.name).c_str());
    ClassDef def;
    def.kind = kind;
    def.name = s.name;
    def.arch = s.arch;
    def.binds = s.binds;
    def.type = s.type;
    def.style = s.style;
    def.label = s.label;
    def.params = s.params;
    def.library = sym_.library();
    def.where = s.where;
    sym_.addClass(std::move(def));
    return s;
  }

  ParamDecl param(bool robot) {
    ParamDecl p;
    p.where = peek().where;
    if (robot && (peek().keyword("actuator") || peek().keyword("sensor"))) {
      p.role = next().text;
      p.name = ident("the name of the robot's " + p.role);
      expectPunct(':', "between the name and the class");
      p.cls = ident("the " + p.role + " class");
      return p;
    }
    if (peek().keyword("list")) {
      next();
      p.is_list = true;
      if (acceptPunct('[')) {
        while (true) {
          p.members.push_back(param(false));
          if (acceptPunct(',')) continue;
          break;
        }
        expectPunct(']', "closing the list's members");
        return p;
      }
    }
    if (peek().keyword("const")) {
      next();
      p.is_const = true;
    }
    std::vector<std::string> words;
    while (peek().kind == Tok::kIdent) words.push_back(next().text);
    if (words.size() < 2) {
      if (words.empty()) expected("a parameter type");
      expected("a parameter name after type '" + words[0] + "'");
    }
    p.name = words.back();
    words.pop_back();
    for (const std::string& w : words) p.type += (p.type.empty() ? "" : " ") + w;
    if (acceptPunct('=')) {
      if (peek().kind != Tok::kInit) expected("an initializer {...} for parameter " + p.name);
      p.has_init = true;
      p.init = next().text;
    }
    return p;
  }

  // inst* [<x,y>] [|label|] NAME 'from' (CLASS '(' args ')' | '[' args ']') ';'
  Statement inst(K kind) {
    Statement s;
    s.kind = kind;
    s.where = peek().where;
    s.keyword = next().text;
    s.gui = optGui();
    s.has_label = optLabel(s.label);
    s.name = ident("the name of the instance");
    if (!peek().keyword("from")) expected("'from' after " + s.keyword + " " + s.name);
    next();
    if (kind == K::kInstGroup) {
      if (!peek().punct('[')) expected("'[' after 'from' in instGroup");
      s.expr = expr(false);
    } else {
      const Token& cls = peek();
      if (cls.kind != Tok::kIdent) expected("a class name after 'from'");
      s.from = cls.text;
      s.expr = expr(false);
      if (s.expr.kind != Expr::Kind::kAgent) fail(cls.where, "expected '" + s.from + "(' after 'from'");
    }
    expectPunct(';', ("after " + s.keyword + " " + s.name).c_str());
    NamedDef d;
    d.name = s.name;
    d.arch = sym_.arch();
    d.kind = kind;
    d.from = s.from;
    d.expr = s.expr;
    d.gui = s.gui;
    d.has_label = s.has_label;
    d.label = s.label;
    d.library = sym_.library();
    d.where = s.where;
    sym_.addNamed(std::move(d));
    return s;
  }

  // ---- agent expressions ---------------------------------------------------------------------
  Expr expr(bool top_level) {
    Nesting nesting(*this);
    Expr e;
    e.where = peek().where;
    // Inline names: NAME ':' ...
    while (peek().kind == Tok::kIdent && peek(1).punct(':')) {
      const Token& n = next();
      next();
      if (!e.names.empty())
        fail(n.where, "second inline name '" + n.text + ":' after '" + e.names.back() +
                          ":' (mlab-2.0 syntax `name:name:CLASS` is not CDL)");
      e.names.push_back(n.text);
    }
    const Token& t = peek();
    if (t.punct('[')) {
      next();
      e.kind = Expr::Kind::kGroup;
      e.args = args(']');
      expectPunct(']', "closing the group");
    } else if (t.kind == Tok::kIdent && peek(1).punct('(')) {
      e.kind = Expr::Kind::kAgent;
      e.name = t.text;
      e.name_where = t.where;
      next();
      const ClassDef* cls = opt_.resolve_names ? sym_.findClass(e.name) : nullptr;
      if (opt_.resolve_names && !cls && !sym_.findNamed(e.name)) fail(t.where, unknownClassMessage(e.name));
      next();  // (
      e.args = args(')');
      if (!peek().punct(')')) expectPunct(')', ("closing the arguments of " + e.name).c_str());  // (message only on failure)
      next();
      if (cls) checkParamNames(*cls, e);
    } else if (t.kind == Tok::kIdent) {
      e.kind = Expr::Kind::kRef;
      e.name = t.text;
      e.name_where = t.where;
      next();
      if (opt_.resolve_names && !sym_.findNamed(e.name) && !sym_.findClass(e.name))
        fail(t.where, undefinedNameMessage(e.name));
    } else {
      if (top_level) expected("an agent");
      expected("an agent, a group '[...]' or a name");
    }
    e.gui = optGui();
    e.has_label = optLabel(e.label);
    return e;
  }

  std::string unknownClassMessage(const std::string& name) const {
    std::string m = "unknown agent class '" + name + "'";
    if (!sym_.arch().empty()) m += " (not defined for architecture " + sym_.arch() + ")";
    return m;
  }

  std::string undefinedNameMessage(const std::string& name) const {
    std::string m = "undefined name '" + name + "'";
    if (name[0] != '$' && sym_.findNamed("$" + name))
      m += ": the libraries define only the private '$" + name + "'";
    else if (!sym_.arch().empty())
      m += " (no state, trigger or agent of that name for architecture " + sym_.arch() + ")";
    return m;
  }

  // Non-% link names must be parameters of the class (or `bound_to` of a binding point).
  void checkParamNames(const ClassDef& cls, const Expr& e) {
    for (const Link& l : e.args) {
      if (!l.is_link || l.pushed) continue;
      if (l.name == "bound_to" &&
          (cls.kind == K::kDefIBP || cls.kind == K::kDefOBP || cls.kind == K::kDefRBP))
        continue;
      if (cls.findParam(l.name)) continue;
      if (cls.kind == K::kDefOBP || cls.kind == K::kDefIBP || cls.kind == K::kDefRBP)
        fail(l.where, "binding point '" + cls.name + "' has no input '" + l.name +
                          "' (inputs: " + paramList(cls) + ")");
      warn(l.where, "'" + cls.name + "' has no parameter '" + l.name + "'");
    }
  }
  static std::string paramList(const ClassDef& cls) {
    std::string out;
    for (const ParamDecl& p : cls.params) out += (out.empty() ? "" : ", ") + p.name;
    return out.empty() ? "none" : out;
  }

  // A link starts with %name, or NAME ['[' INDEX ']'] [<x,y>] [|label|] '='.
  bool linkAhead() const {
    if (peek().kind == Tok::kPercent) return true;
    if (peek().kind != Tok::kIdent) return false;
    std::size_t i = 1;
    if (peek(i).punct('[')) {
      if (peek(i + 1).kind != Tok::kIdent || !peek(i + 2).punct(']')) return false;
      i += 3;
    }
    if (peek(i).punct('<')) i += 5;
    if (peek(i).kind == Tok::kLabel) ++i;
    return peek(i).punct('=');
  }

  std::vector<Link> args(char close) {
    std::vector<Link> out;
    while (!peek().punct(close)) {
      if (peek().kind == Tok::kEnd) expected(std::string("'") + close + "'");
      if (peek().punct(',')) {  // tolerate an empty element (`,,` or a trailing ',')
        next();
        continue;
      }
      out.push_back(arg());
      if (!acceptPunct(',')) break;
    }
    return out;
  }

  Link arg() {
    Link l;
    l.where = peek().where;
    if (!linkAhead()) {
      l.is_link = false;
      l.value.push_back(expr(false));
      return l;
    }
    if (peek().kind == Tok::kPercent) l.pushed = true;
    l.name = next().text;
    if (acceptPunct('[')) {
      l.has_index = true;
      l.index = ident("an index name");
      expectPunct(']', "closing the index");
    }
    l.gui = optGui();
    l.has_label = optLabel(l.label);
    if (!peek().punct('=')) expectPunct('=', ("after " + std::string(l.pushed ? "%" : "") + l.name).c_str());
    next();
    l.value.push_back(value());
    return l;
  }

  Expr value() {
    Expr e;
    e.where = peek().where;
    const Token& t = peek();
    if (t.punct(',') || t.punct(')') || t.punct(']')) {
      e.kind = Expr::Kind::kEmpty;
      return e;
    }
    if (t.punct('^')) {
      next();
      e.kind = Expr::Kind::kCaret;
    } else if (t.kind == Tok::kInit) {
      next();
      std::size_t b = t.text.find_first_not_of(" \t\r\n");
      if (b != std::string::npos && t.text[b] == '^') {
        e.kind = Expr::Kind::kPushUp;
        pushUp(t, t.text.substr(b + 1), e);
      } else {
        e.kind = Expr::Kind::kInit;
        e.text = t.text;
      }
    } else if (t.keyword("if")) {
      return rule();
    } else {
      return expr(false);
    }
    e.gui = optGui();
    e.has_label = optLabel(e.label);
    return e;
  }

  // `{^}`, `{^Type %name}`, `{^%name}`, `{^Type}`.
  void pushUp(const Token& t, const std::string& body, Expr& e) {
    std::size_t i = 0;
    auto skip = [&] { while (i < body.size() && (body[i] == ' ' || body[i] == '\t' || body[i] == '\n' || body[i] == '\r')) ++i; };
    auto word = [&] {
      std::size_t s = i;
      while (i < body.size() && (std::isalnum(static_cast<unsigned char>(body[i])) || body[i] == '_')) ++i;
      return body.substr(s, i - s);
    };
    skip();
    if (i < body.size() && body[i] != '%') e.text = word();
    skip();
    if (i < body.size() && body[i] == '%') {
      ++i;
      e.push_name = word();
      if (e.push_name.empty()) fail(t.where, "expected a name after '%' in {^...}");
    }
    skip();
    if (i != body.size()) fail(t.where, "malformed push-up initializer {^" + body + "}");
  }

  Expr rule() {
    Expr e;
    e.kind = Expr::Kind::kRule;
    e.where = peek().where;
    next();  // if
    if (!peek().punct('[')) expected("'[' after 'if'");
    next();
    e.args = args(']');
    expectPunct(']', "closing the rule's trigger group");
    e.gui = optGui();
    e.has_label = optLabel(e.label);
    if (!peek().keyword("goto")) expected("'goto' after the rule's trigger");
    next();
    e.name_where = peek().where;
    e.name = ident("a state name after 'goto'");
    return e;
  }

  // Groups, agent arguments and rules nest only through expr(), so counting its depth bounds the
  // recursion: a hostile `[[[[...` must become an error, not a stack overflow. MissionLab's missions
  // nest a few levels; lowering checks wiring to the same depth.
  static constexpr int kMaxNesting = 200;
  struct Nesting {
    explicit Nesting(Parser& p) : parser(p) {
      if (++parser.depth_ > kMaxNesting)
        parser.fail(parser.peek().where, "expression nests more than " + std::to_string(kMaxNesting) + " levels deep");
    }
    ~Nesting() { --parser.depth_; }
    Nesting(const Nesting&) = delete;
    Nesting& operator=(const Nesting&) = delete;
    Parser& parser;
  };

  std::vector<Token> toks_;
  std::size_t pos_ = 0;
  int depth_ = 0;
  std::string path_;
  SymbolTable& sym_;
  std::vector<Warning>* warnings_;
  ParseOptions opt_;
};

}  // namespace

Expected<File> parseFile(std::string_view text, const std::string& path, SymbolTable& symbols,
                         std::vector<Warning>* warnings, const ParseOptions& options) {
  auto tokens = lex(text, path);
  if (!tokens) return tokens.error();
  try {
    return Parser(std::move(tokens.value()), path, symbols, warnings, options).run();
  } catch (const InputError& e) {
    return e.error;
  }
}

namespace {
// The first `bindArch A.B...` among `tokens`.
bool boundArchIn(const std::vector<Token>& t, BoundArch& out) {
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    if (!t[i].keyword("bindArch") || t[i + 1].kind != Tok::kIdent) continue;
    out.name = t[i + 1].text;
    out.where = t[i + 1].where;
    for (std::size_t j = i + 2; j + 1 < t.size() && t[j].punct('.') && t[j + 1].kind == Tok::kIdent; j += 2)
      out.name += "." + t[j + 1].text;
    return true;
  }
  return false;
}
}  // namespace

BoundArch findBoundArch(std::string_view text) {
  // `bindArch` comes first in every mission: lex only up to the ';' after the first occurrence of the
  // word, and the whole file when that prefix does not settle it (a `bindArch` inside a comment, say).
  BoundArch arch;
  std::size_t at = std::string_view::npos;
  for (std::size_t i = 0; i + 8 <= text.size() && at == std::string_view::npos; ++i) {
    bool match = true;
    for (std::size_t k = 0; k < 8 && match; ++k) match = (text[i + k] | 0x20) == "bindarch"[k];
    if (match) at = i;
  }
  if (at == std::string_view::npos) return arch;
  if (const std::size_t semi = text.find(';', at); semi != std::string_view::npos)
    if (auto prefix = lex(text.substr(0, semi + 1), ""); prefix && boundArchIn(prefix.value(), arch)) return arch;
  if (auto tokens = lex(text, ""); tokens) boundArchIn(tokens.value(), arch);
  return arch;
}

Error placeLibraryError(Error error, const BoundArch& arch, const std::string& path) {
  if (error.code == ErrorCode::kBadInput && error.where.file.empty() && !arch.name.empty()) {
    error.where = arch.where;
    error.where.file = path;
  } else if (error.where.file.empty()) {
    error.where.file = path;
  }
  return error;
}

}  // namespace mforge::cdl
