// Lexer and parser unit tests: token kinds, positions, and exact line:col of errors.
#include <gtest/gtest.h>

#include "mforge/cdlgen/lexer.hpp"
#include "mforge/cdlgen/library.hpp"
#include "mforge/cdlgen/frontend.hpp"
#include "mforge/cdlgen/parser.hpp"

namespace mforge::cdl {
namespace {

TEST(Lexer, TokenKindsAndPositions) {
  auto t = lex("instbp<1,2> |a label| $AN_1 from movement(%g = {0.5, 1}, x = {^Range_01 %k});\n"
               "# cpp marker\n// comment\n/* block */ sample-3dRobot1:Hidden*",
               "t.cdl");
  ASSERT_TRUE(t.ok()) << t.error().str();
  const auto& v = t.value();
  EXPECT_TRUE(v[0].keyword("instBP"));  // keywords match without regard to case
  EXPECT_TRUE(v[1].punct('<'));
  EXPECT_EQ(v[2].kind, Tok::kNumber);
  EXPECT_EQ(v[6].kind, Tok::kLabel);
  EXPECT_EQ(v[6].text, "a label");
  EXPECT_EQ(v[7].text, "$AN_1");
  EXPECT_EQ(v[7].where.col, 23);
  EXPECT_EQ(v[11].kind, Tok::kPercent);
  EXPECT_EQ(v[11].text, "g");
  EXPECT_EQ(v[13].kind, Tok::kInit);
  EXPECT_EQ(v[13].text, "0.5, 1");
  const Token& robot = v[v.size() - 4];
  EXPECT_EQ(robot.text, "sample-3dRobot1");
  EXPECT_EQ(robot.where.line, 4);
  EXPECT_EQ(robot.where.col, 13);
  EXPECT_EQ(v[v.size() - 2].text, "Hidden*");
  EXPECT_EQ(v.back().kind, Tok::kEnd);
}

TEST(Lexer, GotoIsAKeywordGoToIsAName) {
  auto t = lex("goto GoTo", "t.cdl");
  ASSERT_TRUE(t.ok());
  EXPECT_TRUE(t.value()[0].keyword("goto"));
  EXPECT_EQ(t.value()[1].kind, Tok::kIdent);
}

TEST(Lexer, ErrorsCarryLineAndColumn) {
  auto a = lex("bindArch AuRA;\n  x = {1.0", "a.cdl");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().str(), "a.cdl:2:7: error: unterminated initializer (missing '}')");
  auto b = lex("\n\n   /* never closed", "b.cdl");
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().str(), "b.cdl:3:4: error: unterminated comment");
  auto c = lex("a @ b", "c.cdl");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().str(), "c.cdl:1:3: error: unexpected character '@'");
  EXPECT_EQ(c.error().code, ErrorCode::kBadInput);
}

TEST(Parser, SyntaxOnlyShapes) {
  SymbolTable sym;
  ParseOptions syntax;
  syntax.resolve_names = false;
  auto f = parseFile("bindArch AuRA.urban;\n"
                     "instGroup $G from [ %Goal_Location = {1, 2}, GoTo ];\n"
                     "X:[ FSA1:FSA( society[Start]<5,6>|Start| = $G,\n"
                     "  rules[Start]<1,1>|Start| = if [ %Delay = {3}, Wait ]<2,2>|T1| goto Start ) ]<10,10>\n",
                     "s.cdl", sym, nullptr, syntax);
  ASSERT_TRUE(f.ok()) << f.error().str();
  ASSERT_EQ(f->statements.size(), 3u);
  EXPECT_EQ(f->statements[0].arch, "AuRA.urban");
  EXPECT_EQ(sym.arch(), "AuRA.urban");
  const Expr& top = f->statements[2].expr;
  EXPECT_EQ(top.names[0], "X");
  EXPECT_EQ(top.gui.x, 10);
  const Expr& fsa = top.args[0].value[0];
  EXPECT_EQ(fsa.kind, Expr::Kind::kAgent);
  EXPECT_EQ(fsa.names[0], "FSA1");
  ASSERT_EQ(fsa.args.size(), 2u);
  EXPECT_EQ(fsa.args[0].index, "Start");
  EXPECT_EQ(fsa.args[0].label, "Start");
  EXPECT_EQ(fsa.args[0].gui.y, 6);
  const Expr& rule = fsa.args[1].value[0];
  EXPECT_EQ(rule.kind, Expr::Kind::kRule);
  EXPECT_EQ(rule.name, "Start");
  EXPECT_EQ(rule.label, "T1");
  EXPECT_EQ(rule.where.line, 4);
  EXPECT_EQ(rule.where.col, 30);
  EXPECT_EQ(fsa.args[1].where.line, 4);
  EXPECT_EQ(fsa.args[1].where.col, 3);
}

TEST(Parser, PushUpForms) {
  SymbolTable sym;
  ParseOptions syntax;
  syntax.resolve_names = false;
  auto f = parseFile("A:[ %x = {^}, B( w = {^Range_01 %gain}, y = {^ %z}) ]", "p.cdl", sym, nullptr, syntax);
  ASSERT_TRUE(f.ok()) << f.error().str();
  const Expr& b = f->statements[0].expr.args[1].value[0];
  EXPECT_EQ(b.args[0].value[0].kind, Expr::Kind::kPushUp);
  EXPECT_EQ(b.args[0].value[0].text, "Range_01");
  EXPECT_EQ(b.args[0].value[0].push_name, "gain");
  EXPECT_EQ(b.args[1].value[0].push_name, "z");
}

TEST(Parser, SyntaxErrorsAtExactPositions) {
  SymbolTable sym;
  ParseOptions syntax;
  syntax.resolve_names = false;
  auto a = parseFile("bindArch AuRA\ninstGroup", "e.cdl", sym, nullptr, syntax);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().str(), "e.cdl:2:1: error: expected ';' after bindArch, found keyword 'instGroup'");
  auto b = parseFile("X:[ FSA( rules[S] = if [ Immediate ] S ) ]", "e.cdl", sym, nullptr, syntax);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().str(), "e.cdl:1:38: error: expected 'goto' after the rule's trigger, found 'S'");
  auto c = parseFile("instBP<1,x> $A from movement();", "e.cdl", sym, nullptr, syntax);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().str(), "e.cdl:1:10: error: expected the y of a <x,y> position, found 'x'");
  auto d = parseFile("a:b:C()", "e.cdl", sym, nullptr, syntax);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().where.line, 1);
  EXPECT_EQ(d.error().where.col, 3);
}

// Fuzzing found `[[[[...` overflowing the stack of the recursive descent; deep nesting is an error at
// the first bracket past the limit, while a few hundred levels of the same text inside the limit parse.
TEST(Parser, DeepNestingIsAnErrorNotAStackOverflow) {
  SymbolTable sym;
  ParseOptions syntax;
  syntax.resolve_names = false;
  auto nested = [](int depth) {
    return "X:" + std::string(static_cast<std::size_t>(depth), '[') + " GoTo " +
           std::string(static_cast<std::size_t>(depth), ']');
  };
  auto ok = parseFile(nested(150), "d.cdl", sym, nullptr, syntax);
  EXPECT_TRUE(ok.ok()) << ok.error().str();
  for (int depth : {250, 100000}) {
    auto deep = parseFile(nested(depth), "d.cdl", sym, nullptr, syntax);
    ASSERT_FALSE(deep.ok());
    EXPECT_EQ(deep.error().code, ErrorCode::kBadInput);
    EXPECT_EQ(deep.error().str(), "d.cdl:1:203: error: expression nests more than 200 levels deep");
  }
  auto rules = parseFile("X:[ FSA( rules[S] = if " + std::string(100000, '[') + " Immediate ] goto S ) ]", "r.cdl",
                         sym, nullptr, syntax);
  ASSERT_FALSE(rules.ok());
  EXPECT_NE(rules.error().message.find("nests more than 200 levels"), std::string::npos) << rules.error().str();
}

TEST(Parser, NamesResolveAgainstTheSymbolTable) {
  auto sym = loadLibraries(LibraryOptions{}, "AuRA.urban");
  ASSERT_TRUE(sym.ok()) << sym.error().str();
  SymbolTable table = sym.value();
  table.setArch("");
  auto bad = parseFile("bindArch AuRA.urban;\ninstGroup $G from [\n  GoToo ];", "n.cdl", table);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().str(),
            "n.cdl:3:3: error: undefined name 'GoToo' (no state, trigger or agent of that name for "
            "architecture AuRA.urban)");
  auto cls = parseFile("bindArch AuRA.urban;\ninstBP $B from movment(v = );", "n.cdl", table);
  ASSERT_FALSE(cls.ok());
  EXPECT_EQ(cls.error().str(),
            "n.cdl:2:16: error: unknown agent class 'movment' (not defined for architecture AuRA.urban)");
  auto input = parseFile("bindArch AuRA.urban;\ninstBP $B from movement(speed = );", "n.cdl", table);
  ASSERT_FALSE(input.ok());
  EXPECT_EQ(input.error().str(),
            "n.cdl:2:25: error: binding point 'movement' has no input 'speed' (inputs: v, base_vel)");
}

TEST(Parser, FindBoundArch) {
  const BoundArch naval = findBoundArch("/* bindArch X; */\nbindArch AuRA.naval;");
  EXPECT_EQ(naval.name, "AuRA.naval");
  EXPECT_EQ(naval.where.line, 2);
  EXPECT_EQ(naval.where.col, 10);
  EXPECT_EQ(findBoundArch("GoTo").name, "");
  EXPECT_EQ(findBoundArch("bindArch AuRA;").name, "AuRA");
  EXPECT_EQ(findBoundArch("/* bindarch */ bindArch").name, "");  // no name: binds none
}

// An architecture no library defines is an error at the mission's bindArch name.
TEST(Parser, UnknownArchitectureIsPlacedAtItsName) {
  auto m = parseMissionText("/* x */\n  bindArch Mars.Rover;\n", "u.cdl");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kBadInput);
  EXPECT_EQ(m.error().where.str(), "u.cdl:2:12") << m.error().str();
  EXPECT_NE(m.error().message.find("unknown architecture 'Mars.Rover'"), std::string::npos) << m.error().str();
}

}  // namespace
}  // namespace mforge::cdl
