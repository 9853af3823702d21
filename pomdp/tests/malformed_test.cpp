// Malformed inputs: one small text per error path of each reader, asserting the exact line and
// column (hand-counted in the comments) and a fragment of the message.
#include <gtest/gtest.h>

#include <string>

#include "mforge/pomdp/io.hpp"
#include "mforge/pomdp/policy_io.hpp"

namespace mforge::pomdp {
namespace {

struct Case {
  const char* name;
  std::string text;
  int line;
  int col;
  const char* message;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

void expectError(const Expected<Model>& m, const Case& c, const std::string& file) {
  ASSERT_FALSE(m.ok()) << c.name << " was accepted";
  const Error& e = m.error();
  EXPECT_EQ(e.code, ErrorCode::kBadInput) << e.str();
  EXPECT_EQ(e.where.file, file);
  EXPECT_EQ(e.where.line, c.line) << e.str();
  EXPECT_EQ(e.where.col, c.col) << e.str();
  EXPECT_NE(e.message.find(c.message), std::string::npos) << e.str();
}

// Five preamble lines; statements start on line 6.
const std::string kPre = "discount: 0.9\nvalues: reward\nstates: 2\nactions: 1\nobservations: 2\n";
// Named variant, four lines (no `values:`): statements start on line 5.
const std::string kNamed = "discount: 0.9\nstates: a b\nactions: go\nobservations: x y\n";

class CassandraMalformed : public ::testing::TestWithParam<Case> {};

TEST_P(CassandraMalformed, ReportsTheExactPlace) {
  const Case& c = GetParam();
  expectError(readCassandra(c.text, "bad.pomdp"), c, "bad.pomdp");
}

// Columns: in "T: 0 : 0 : 0 X", X starts at column 14.
INSTANTIATE_TEST_SUITE_P(
    All, CassandraMalformed,
    ::testing::Values(
        Case{"UnknownKeyword", kPre + "X: 0 : 0 : 0 1.0\n", 6, 1, "expected 'T:', 'O:' or 'R:'"},
        Case{"BadNumber", kPre + "T: 0 : 0 : 0 0.5x\n", 6, 14, "bad number '0.5x'"},
        Case{"LeadingPoint", kPre + "T: 0 : 0 : 0 .5\n", 6, 14, "digit is required before the decimal point"},
        Case{"BadExponent", kPre + "T: 0 : 0 : 0 1e\n", 6, 14, "bad number '1e'"},
        Case{"NegativeProbability", kPre + "T: 0 : 0 : 0 -0.5\n", 6, 14, "negative probability"},
        Case{"ProbabilityAboveOne", kPre + "T: 0 : 0 : 0 1.5\n", 6, 14, "greater than 1"},
        // "T: 0 : 0" then "0.5 0.5 0.5": the third number is at column 9 of line 7.
        Case{"RowTooLong", kPre + "T: 0 : 0\n0.5 0.5 0.5\n", 7, 9, "too many numbers"},
        Case{"RowTooShort", kPre + "T: 0 : 0\n1.0\nO: 0 uniform\n", 8, 1, "needs 2 numbers, got 1"},
        Case{"MatrixTooLong", kPre + "T: 0\n1 0\n0 1\n0\n", 9, 1, "too many numbers"},
        // Truncated matrix: the end of input is line 9, column 1 (after the last newline).
        Case{"MatrixTooShort", kPre + "T: 0\n1 0\n0\n", 9, 1, "got 1 before end of input"},
        Case{"ObservationRowTooShort", kPre + "O: 0 : 1 0.5\n", 7, 1, "needs 2 numbers, got 1"},
        // "T: go : a : c 1.0": 'c' is column 13.
        Case{"UndefinedName", kNamed + "T: go : a : c 1.0\n", 5, 13, "undefined state 'c'"},
        Case{"UndefinedAction", kNamed + "O: run : a : x 1.0\n", 5, 4, "undefined action 'run'"},
        // "T: 0 : 0 : 2 1.0": '2' is column 12.
        Case{"IndexOutOfRange", kPre + "T: 0 : 0 : 2 1.0\n", 6, 12, "state index 2 is out of range"},
        Case{"MissingPreamble", "T: 0 : 0 : 0 1.0\n", 1, 1, "missing 'discount:'"},
        Case{"MissingStates", "discount: 0.9\nactions: 2\nT: 0 : 0 : 0 1.0\n", 3, 1, "missing 'states:'"},
        Case{"DuplicatePreamble", "discount: 0.9\ndiscount: 0.8\nstates: 2\nactions: 1\n", 2, 1, "duplicate 'discount:'"},
        Case{"PreambleAfterSpecs", kPre + "T: 0 identity\nstates: 3\n", 7, 1, "duplicate 'states:'"},
        Case{"LatePreamble", "discount: 0.9\nstates: 2\nactions: 1\nT: 0 identity\nobservations: 2\n", 5, 1,
             "must be in the preamble"},
        // "states: 1000000000": the count is column 9.
        Case{"HugeStates", "discount: 0.9\nstates: 1000000000\nactions: 1\n", 2, 9, "exceed the limit of 5000000"},
        Case{"HugeStateActions", "discount: 0.9\nstates: 5000000\nactions: 100\nT: 0 identity\n", 4, 1,
             "state-action pairs"},
        Case{"ZeroStates", "discount: 0.9\nstates: 0\nactions: 1\n", 2, 9, "at least one state"},
        // "T: 0 : 0 :" has ten characters and no newline: end of input is column 11.
        Case{"TruncatedStatement", kPre + "T: 0 : 0 :", 6, 11, "unexpected end of input"},
        Case{"MissingColon", kPre + "T: 0 : 0 : 0 1.0\nR 0 : 0 : 0 : 0 1\n", 7, 1, "expected 'T:', 'O:' or 'R:'"},
        Case{"QuotedKeyword", kPre + "start: \"uniform\"\n", 6, 8, "expected a state"},
        Case{"DuplicateStart", kPre + "start: uniform\nstart: 0\n", 7, 1, "duplicate 'start'"},
        Case{"StartAfterSpecs", kPre + "T: 0 identity\nstart: 0\n", 7, 1, "right after the preamble"},
        // "start: 0.5 0.2 0.3": the surplus third number is column 16.
        Case{"StartVectorTooLong", kPre + "start: 0.5 0.2 0.3\n", 6, 16, "start vector has 3 entries, expected 2"},
        Case{"StartVectorSum", kPre + "start: 0.5 0.2\n", 6, 1, "start belief sums to 0.7"},
        Case{"StartIncludeEmpty", kPre + "start include:\nT: 0 identity\n", 7, 1, "needs at least one state"},
        Case{"ObservationsInMdp", "discount: 0.9\nstates: 2\nactions: 1\nO: 0 uniform\n", 4, 1,
             "without 'observations:'"},
        Case{"BadValues", "discount: 0.9\nvalues: profit\n", 2, 9, "expected 'reward' or 'cost'"},
        Case{"DiscountOutOfRange", "discount: 1.5\nstates: 1\nactions: 1\n", 1, 11, "not in [0, 1]"},
        // "states: a \"b\"": the bad name is column 11.
        Case{"BadName", "discount: 0.9\nstates: a \"b\"\n", 2, 11, "not a valid state name"},
        Case{"DuplicateName", "discount: 0.9\nstates: a a\n", 2, 11, "duplicate state name 'a'"},
        Case{"KeywordAsName", "discount: 0.9\nstates: a uniform\n", 2, 11, "not a valid state name"},
        Case{"IdentityOnARow", kPre + "T: 0 : 0 identity\n", 6, 10, "only allowed for a whole matrix"},
        Case{"ObservationInMdpReward", "discount: 0.9\nstates: 1\nactions: 1\nT: 0 identity\nR: 0 : 0 : 0 : 0 1\n", 5,
             16, "no 'observations:'"},
        // Row-sum errors point at the last statement that touched the row.
        Case{"RowSumNamesActionAndState", kPre + "T: 0 identity\nO: 0 : 0 : 0 0.5\nO: 0 : 1 : 1 1.0\n", 7, 1,
             "O: action '0', state '0': row sums to 0.5"}));

TEST(CassandraMalformedRows, UntouchedRowNamesActionAndState) {
  auto m = readCassandra(kPre + "T: 0 : 0 : 0 1.0\nO: 0 uniform\n", "bad.pomdp");
  ASSERT_FALSE(m.ok());
  // No statement touched the row: the place is where the state is declared (here `states: 2`).
  EXPECT_EQ(m.error().where.str(), "bad.pomdp:3:1");
  EXPECT_NE(m.error().message.find("T: action '0', state '1': row sums to 0"), std::string::npos) << m.error().str();
  // A named state: its name in `states:`.
  auto named = readCassandra(kNamed + "T: go : a : a 1.0\nO: go uniform\n", "named.pomdp");
  ASSERT_FALSE(named.ok());
  EXPECT_EQ(named.error().where.str(), "named.pomdp:2:11") << named.error().str();
  EXPECT_NE(named.error().message.find("state 'b': row sums to 0"), std::string::npos) << named.error().str();
}

// ----- POMDPX -----

// A valid flat model; the cases below edit one piece of it.
const std::string kVars =
    "<Variable>\n"
    "<StateVar vnamePrev=\"s0\" vnameCurr=\"s1\"><ValueEnum>a b</ValueEnum></StateVar>\n"
    "<ObsVar vname=\"o\"><ValueEnum>x y</ValueEnum></ObsVar>\n"
    "<ActionVar vname=\"act\"><ValueEnum>go</ValueEnum></ActionVar>\n"
    "<RewardVar vname=\"r\"/>\n"
    "</Variable>\n";  // lines 3-8
const std::string kBelief =
    "<InitialStateBelief><CondProb><Var>s0</Var><Parent>null</Parent><Parameter type=\"TBL\"><Entry>"
    "<Instance>-</Instance><ProbTable>uniform</ProbTable></Entry></Parameter></CondProb></InitialStateBelief>\n";
const std::string kObs =
    "<ObsFunction><CondProb><Var>o</Var><Parent>act s1</Parent><Parameter><Entry><Instance>* * -</Instance>"
    "<ProbTable>0.5 0.5</ProbTable></Entry></Parameter></CondProb></ObsFunction>\n";

std::string pomdpx(const std::string& transition, const std::string& extra = "") {
  return "<?xml version=\"1.0\"?>\n<pomdpx version=\"1.0\"><Discount>0.9</Discount>\n" + kVars + kBelief +
         "<StateTransitionFunction><CondProb><Var>s1</Var><Parent>act s0</Parent><Parameter>\n" + transition +
         "\n</Parameter></CondProb></StateTransitionFunction>\n" + kObs + extra + "</pomdpx>\n";
}
// The transition entries are on line 11.
const std::string kGoodEntry = "<Entry><Instance>go - -</Instance><ProbTable>identity</ProbTable></Entry>";

TEST(PomdpxMalformed, TheTemplateIsValid) {
  auto m = readPomdpx(pomdpx(kGoodEntry), "t.pomdpx");
  ASSERT_TRUE(m.ok()) << m.error().str();
  EXPECT_EQ(m->numStates(), 2);
}

class PomdpxMalformedCase : public ::testing::TestWithParam<Case> {};

TEST_P(PomdpxMalformedCase, ReportsTheExactPlace) {
  const Case& c = GetParam();
  expectError(readPomdpx(c.text, "bad.pomdpx"), c, "bad.pomdpx");
}

INSTANTIATE_TEST_SUITE_P(
    All, PomdpxMalformedCase,
    ::testing::Values(
        // "<pomdpx><Discount>0.9</Discount>" is 32 characters: the end of input is column 33.
        Case{"UnterminatedXml", "<pomdpx><Discount>0.9</Discount>", 1, 33, "<pomdpx> opened at 1:1 is not closed"},
        // The stray </pomdpx> starts at column 22.
        Case{"BadNesting", "<pomdpx><Discount>0.9</pomdpx></Discount>", 1, 22,
             "end tag </pomdpx> does not match <Discount> opened at 1:9"},
        Case{"UnterminatedComment", "<pomdpx>\n<!-- never closed\n", 3, 1, "comment opened at 2:1 is not closed"},
        Case{"UnquotedAttribute", "<pomdpx version=1.0></pomdpx>", 1, 17, "attribute values must be quoted"},
        Case{"TextAfterRoot", "<pomdpx></pomdpx>\njunk", 2, 1, "content after the root element"},
        Case{"UnknownEntity", "<pomdpx>&nbsp;</pomdpx>", 1, 9, "unknown entity '&nbsp;'"},
        Case{"WrongRoot", "<?xml version=\"1.0\"?>\n<pomdp></pomdp>", 2, 1, "expected <pomdpx>"},
        // Line 11 holds the transition entries; "<Entry><Instance>" is 17 characters.
        Case{"UnknownValue", pomdpx("<Entry><Instance>go c -</Instance><ProbTable>1 0</ProbTable></Entry>"), 11, 21,
             "'c' is not a value of variable 's0'"},
        Case{"InstanceArity", pomdpx("<Entry><Instance>go -</Instance><ProbTable>1 0</ProbTable></Entry>"), 11, 18,
             "<Instance> has 2 values, expected 3"},
        // "<Entry><Instance>go - -</Instance><ProbTable>" is 45 characters: the 5th number is column 54.
        Case{"ProbTableTooLong", pomdpx("<Entry><Instance>go - -</Instance><ProbTable>1 0 0 1 1</ProbTable></Entry>"),
             11, 54, "<ProbTable> has 5 numbers, the instance needs 4"},
        Case{"ProbTableBadNumber", pomdpx("<Entry><Instance>go - -</Instance><ProbTable>1 0 0 x1</ProbTable></Entry>"),
             11, 52, "bad number 'x1'"},
        Case{"NegativeProbability", pomdpx("<Entry><Instance>go - -</Instance><ProbTable>1 0 -1 1</ProbTable></Entry>"),
             11, 50, "negative probability"},
        Case{"IdentityNeedsTwoDashes", pomdpx("<Entry><Instance>go a -</Instance><ProbTable>identity</ProbTable></Entry>"),
             11, 46, "'identity' needs exactly two '-'"},
        Case{"MissingProbTable", pomdpx("<Entry><Instance>go a -</Instance></Entry>"), 11, 1, "<Entry> needs a <ProbTable>"},
        // Extra sections go on line 14 (line 12 closes the transition function, line 13 is the ObsFunction).
        // "<RewardFunction><Func><Var>r</Var><Parent>act " is 46 characters.
        Case{"UnknownVariable", pomdpx(kGoodEntry,
                                       "<RewardFunction><Func><Var>r</Var><Parent>act speed</Parent></Func></RewardFunction>\n"),
             14, 47, "unknown variable 'speed'"},
        Case{"WrongVariableRole", pomdpx(kGoodEntry,
                                         "<RewardFunction><Func><Var>s1</Var><Parent>act</Parent></Func></RewardFunction>\n"),
             14, 28, "'s1' is a next-slice state variable, expected a reward variable"},
        Case{"DecisionDiagram", pomdpx(kGoodEntry,
                                       "<RewardFunction><Func><Var>r</Var><Parent>act</Parent><Parameter type=\"DD\">"
                                       "</Parameter></Func></RewardFunction>\n"),
             14, 66, "parameter type 'DD' is not supported"},
        Case{"UnknownElement", pomdpx(kGoodEntry, "<Horizon>5</Horizon>\n"), 14, 1, "unknown element <Horizon>"},
        // Rows that do not sum to 1 are reported with the flat action and state, at the <CondProb> whose
        // row it is: line 10, after the 25 characters of "<StateTransitionFunction>".
        Case{"RowSum", pomdpx("<Entry><Instance>go - -</Instance><ProbTable>1 0 0 0.5</ProbTable></Entry>"), 10, 26,
             "T: action 'go', state 'b': row sums to 0.5"}));

// ----- JSON -----

class JsonMalformed : public ::testing::TestWithParam<Case> {};

TEST_P(JsonMalformed, ReportsThePlace) {
  const Case& c = GetParam();
  expectError(readModelJson(c.text, "bad.json"), c, "bad.json");
}

const std::string kJsonHead = "{\"format\": \"mforge-pomdp\", \"version\": 1, \"discount\": 0.9,\n";

INSTANTIATE_TEST_SUITE_P(
    All, JsonMalformed,
    ::testing::Values(
        // nlohmann reports the character where the syntax broke: the '}' at column 11 of line 2.
        Case{"Syntax", "{\n\"format\": }\n", 2, 11, "invalid JSON"},
        // Content errors point at the value their path names (a missing member: the object lacking it).
        // {"format": "other"}: the value starts at column 12.
        Case{"WrongFormat", "{\"format\": \"other\"}", 1, 12, "format: expected \"mforge-pomdp\""},
        // ..., "version": 2}: the 2 is column 39.
        Case{"NewerVersion", "{\"format\": \"mforge-pomdp\", \"version\": 2}", 1, 39, "version 2 is not supported"},
        Case{"MissingStates", kJsonHead + "\"actions\": [\"a\"]}", 1, 1, "missing \"states\""},
        Case{"IndexOutOfRange",
             kJsonHead + "\"states\": [\"s\"], \"actions\": [\"a\"], \"initial_belief\": [1], \"transition\": [[[0, 1, 1]]]}",
             2, 79, "transition[0][0][1]: index 1 is out of range"},  // "[[[0, " starts at 73
        // Fuzzing: a name with a space converted to a .pomdpx that could not be read back (exit 0).
        // Line 2: "states": [ is 11 characters.
        Case{"BlankInName", kJsonHead + "\"states\": [\"far empty\"], \"actions\": [\"a\"]}", 2, 12,
             "states[0]: \"far empty\" is not a name"},
        Case{"WildcardName", kJsonHead + "\"states\": [\"s\"], \"actions\": [\"*\"]}", 2, 30,  // after 29 characters
             "actions[0]: \"*\" is not a name"},
        Case{"RepeatedName", kJsonHead + "\"states\": [\"s\", \"t\", \"s\"], \"actions\": [\"a\"]}", 2, 22,  // the third "s"
             "states[2]: \"s\" is listed twice"},
        // Rows that are not distributions point at the row's first entry, a row without entries at its
        // matrix (column 94: "[0, 0, 0.5]"; 82: the matrix "[[1, 1, 1]]"); a bad probability at itself.
        Case{"RowSum",
             kJsonHead + "\"states\": [\"s\", \"t\"], \"actions\": [\"a\"], \"initial_belief\": [1, 0], "
                         "\"transition\": [[[1, 1, 1], [0, 0, 0.5]]]}",
             2, 94, "transition[0][1]: action 'a', state 's': row sums to 0.5, not 1"},
        Case{"EmptyRow",
             kJsonHead + "\"states\": [\"s\", \"t\"], \"actions\": [\"a\"], \"initial_belief\": [1, 0], "
                         "\"transition\": [[[1, 1, 1]]]}",
             2, 82, "transition[0]: action 'a', state 's': row sums to 0, not 1"},
        Case{"BadProbability",
             kJsonHead + "\"states\": [\"s\"], \"actions\": [\"a\"], \"initial_belief\": [1], "
                         "\"transition\": [[[0, 0, 7]]]}",
             2, 82, "transition[0][0][2]: probability 7 is not in [0, 1]"},
        Case{"BeliefSum",
             kJsonHead + "\"states\": [\"s\"], \"actions\": [\"a\"], \"initial_belief\": [3], "
                         "\"transition\": [[[0, 0, 1]]]}",
             2, 54, "initial_belief: the start belief sums to 3, not 1"}));

// ----- policy JSON -----

// Fuzzing found members of the wrong type ("format": 5, "version": "1", "start_node": "x") escaping
// as nlohmann type_error exceptions (exit 4) and a start_node of 1e30 converted to long (undefined
// behaviour). Each must be a bad-input error naming the member.
TEST(PolicyJsonMalformed, WrongTypesAreBadInput) {
  auto model = readCassandra(kNamed + "T: go identity\nO: go uniform\nR: go : * : * : * 1\n", "m.pomdp");
  ASSERT_TRUE(model.ok()) << model.error().str();
  const std::string nodes = "\"nodes\": [{\"id\": 0, \"action\": \"go\", \"successors\": {\"x\": 0, \"y\": 0}}]";
  const std::string head = "{\"format\": \"mforge-policy\", \"version\": 1, " + nodes;
  auto good = readPolicyJson(head + ", \"start_node\": 0}", "p.json", *model);
  ASSERT_TRUE(good.ok()) << good.error().str();
  struct Bad {
    std::string text;
    const char* message;
  };
  for (const Bad& b : {Bad{"{\"format\": 5}", "not an mforge policy"},
                       Bad{"[\"mforge-policy\"]", "not an mforge policy"},
                       Bad{"{\"format\": \"mforge-policy\", \"version\": \"1\", " + nodes + "}", "unsupported policy version"},
                       Bad{"{\"format\": \"mforge-policy\", \"version\": 1.0, " + nodes + "}", "unsupported policy version"},
                       Bad{head + ", \"start_node\": \"x\"}", "start_node: expected a node index"},
                       Bad{head + ", \"start_node\": 1e30}", "start_node: expected a node index"},
                       Bad{head + ", \"start_node\": 18446744073709551615}", "is not a node"},
                       Bad{head + ", \"start_node\": -1}", "start_node -1 is not a node"}}) {
    Expected<PolicyGraph> g = [&] {
      try {
        return readPolicyJson(b.text, "p.json", *model);
      } catch (const std::exception& e) {
        ADD_FAILURE() << b.text << " threw " << e.what();
        return Expected<PolicyGraph>(Error{});
      }
    }();
    ASSERT_FALSE(g.ok()) << b.text;
    EXPECT_EQ(g.error().code, ErrorCode::kBadInput) << b.text;
    EXPECT_EQ(g.error().where.file, "p.json");
    EXPECT_NE(g.error().message.find(b.message), std::string::npos) << b.text << " -> " << g.error().str();
  }
}


// A graph that is not closed (a successor missing for an observation the node's action can produce) is
// reported at the node in the file that declares it, in either policy format.
TEST(PolicyMalformed, AnOpenGraphIsReportedAtTheNode) {
  auto model = readCassandra(kNamed + "T: go identity\nO: go uniform\nR: go : * : * : * 1\n", "m.pomdp");
  ASSERT_TRUE(model.ok()) << model.error().str();
  // Node 1 has no successor for "y"; its object starts on line 3, column 3.
  const std::string json = "{\"format\": \"mforge-policy\", \"version\": 1, \"nodes\": [\n"
                           "  {\"id\": 0, \"action\": \"go\", \"successors\": {\"x\": 1, \"y\": 0}},\n"
                           "  {\"id\": 1, \"action\": \"go\", \"successors\": {\"x\": 0}}\n], \"start_node\": 0}\n";
  auto g = readPolicyJson(json, "p.json", *model);
  ASSERT_TRUE(g.ok()) << g.error().str();
  auto closed = checkClosed(*model, *g);
  ASSERT_FALSE(closed.ok());
  EXPECT_EQ(closed.error().where.str(), "p.json:3:3") << closed.error().str();
  EXPECT_NE(closed.error().message.find("node 1: no successor for observation y"), std::string::npos);
  // pomdp-solve's .pg: one line per node, the node's id first; node 1 is line 2.
  auto pg = readPg("0 0 1 0\n1 0 0 -\n", "p.pg", *model);
  ASSERT_TRUE(pg.ok()) << pg.error().str();
  auto closed_pg = checkClosed(*model, *pg);
  ASSERT_FALSE(closed_pg.ok());
  EXPECT_EQ(closed_pg.error().where.str(), "p.pg:2:1") << closed_pg.error().str();
  // The location is not part of the graph's value.
  PolicyGraph unlocated = *g;
  unlocated.node_where.clear();
  EXPECT_TRUE(*g == unlocated);
}

}  // namespace
}  // namespace mforge::pomdp
