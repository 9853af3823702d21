// Mutated inputs for the readers that have no mutation test of their own (the overlay, case-library
// and run-log readers do: sim/tests, casebase/tests): POMDP models in all three formats, policies,
// MDP files, Q-table files, binding files and CDL missions. Each mutant must give a value or a
// kBadInput error at a position (line and column from 1), never a crash, a hang or an exception.
// The mutants are the same on every machine (seeded); MFORGE_MUTATIONS=N runs N per reader instead,
// which is how to fuzz them longer under -DMFORGE_SANITIZE=ON.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mforge/cdlgen/binding.hpp"
#include "mforge/cdlgen/frontend.hpp"
#include "mforge/pomdp/io.hpp"
#include "mforge/pomdp/policy_io.hpp"
#include "mforge/rltrain/mdp.hpp"
#include "mforge/rltrain/qtable_file.hpp"
#include "mforge/support/files.hpp"
#include "mutation.hpp"

namespace {

using mforge::Error;
using mforge::ErrorCode;
using mforge::testing::Mutator;

std::string source(const std::string& relative) {
  auto text = mforge::readFile(std::string(MFORGE_SOURCE_DIR) + "/" + relative);
  EXPECT_TRUE(text) << text.error().str();
  return text ? *text : std::string();
}

// Reads one mutant: no value means it was accepted, else the reader's error.
using Read = std::function<std::optional<Error>(const std::string& text)>;

struct Outcome {
  int accepted = 0, refused = 0;
};

// `count` mutants of `text` (1-4 edits each from `alphabet`) through `read`.
Outcome mutate(const std::string& name, const std::string& text, std::string_view alphabet, const Read& read,
               std::uint64_t seed, int count = mforge::testing::mutationCount(300)) {
  Mutator mutator(seed);
  Outcome out;
  EXPECT_FALSE(read(text).has_value()) << name << ": the unmutated input is refused: " << read(text)->str();
  for (int i = 0; i < count; ++i) {
    const std::string m = mutator(text, 1 + i % 4, alphabet);
    const std::optional<Error> e = read(m);
    if (!e) {
      ++out.accepted;
      continue;
    }
    ++out.refused;
    EXPECT_EQ(e->code, ErrorCode::kBadInput) << name << " mutant " << i << ": " << e->str();
    EXPECT_GE(e->where.line, 1) << name << " mutant " << i << ": " << e->str();
    EXPECT_GE(e->where.col, 1) << name << " mutant " << i << ": " << e->str();
    EXPECT_FALSE(e->message.empty()) << name << " mutant " << i;
  }
  // A test that refused nothing, or everything, would not have exercised the reader.
  EXPECT_GT(out.refused, 0) << name;
  return out;
}

template <class T>
std::optional<Error> errorOf(const mforge::Expected<T>& r) {
  if (r) return std::nullopt;
  return r.error();
}

constexpr std::string_view kCassandraAlphabet = "0123456789.-+e: \n\t#*abcdeimnorstuvwxyTRO";
constexpr std::string_view kJsonAlphabet = "0123456789.-+eE \n{}[]\",:truefalsn\\";

mforge::pomdp::Model roomClearing() {
  auto m = mforge::pomdp::readCassandra(source("examples/room_clearing/room_clearing.POMDP"), "room_clearing.POMDP");
  EXPECT_TRUE(m) << m.error().str();
  return *m;
}

TEST(ReaderMutation, PomdpModelsInEveryFormat) {
  using namespace mforge::pomdp;
  const Model model = roomClearing();
  mutate("cassandra", source("examples/room_clearing/room_clearing.POMDP"), kCassandraAlphabet,
         [](const std::string& t) { return errorOf(readCassandra(t, "m.POMDP")); }, 1);
  mutate("pomdpx", writePomdpx(model), "0123456789.-e <>/=\"\n abcdefilmnoprstuvxyAPIST*",
         [](const std::string& t) { return errorOf(readPomdpx(t, "m.pomdpx")); }, 2);
  mutate("model json", writeModelJson(model), kJsonAlphabet,
         [](const std::string& t) { return errorOf(readModelJson(t, "m.json")); }, 3);
}

TEST(ReaderMutation, Policies) {
  using namespace mforge::pomdp;
  const Model model = roomClearing();
  const std::string json = source("examples/room_clearing/room_clearing.policy.json");
  auto graph = readPolicyJson(json, "p.json", model);
  ASSERT_TRUE(graph) << graph.error().str();
  mutate("policy json", json, kJsonAlphabet,
         [&model](const std::string& t) { return errorOf(readPolicyJson(t, "p.json", model)); }, 4);
  mutate("pg", writePg(*graph), "0123456789-X \n\t#",
         [&model](const std::string& t) { return errorOf(readPg(t, "p.pg", model)); }, 5);
}

TEST(ReaderMutation, MdpFiles) {
  for (const char* file : {"chain.mdp", "absorbing.mdp"}) {
    mutate(file, source(std::string("rltrain/tests/data/") + file), kCassandraAlphabet,
           [](const std::string& t) { return errorOf(mforge::rltrain::readMdpText(t, "m.mdp")); }, 6);
  }
}

TEST(ReaderMutation, QTableFiles) {
  mforge::sim::QTable t;
  t.robot = "Robot1";
  t.states = 4;
  t.actions = 2;
  t.triggers = {"Near", "Seen"};
  t.assemblages = {"Wait", "Intercept"};
  t.runs = 3;
  t.q = {0.5, -1.25, 0, 2, 1e-3, 7, -0.0625, 3};
  const std::string text = mforge::rltrain::qTableFileJson({t}, "m.cdl");
  const std::string path = ::testing::TempDir() + "/reader_mutation.qtable.json";
  mutate("q-table", text, kJsonAlphabet, [&path](const std::string& m) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return std::optional<Error>(Error{ErrorCode::kInternal, "cannot write " + path, {}});
    std::fwrite(m.data(), 1, m.size(), f);
    std::fclose(f);
    return errorOf(mforge::rltrain::readQTableFile(path));
  }, 7);
  std::remove(path.c_str());
}

TEST(ReaderMutation, BindingFiles) {
  const mforge::pomdp::Model model = roomClearing();
  mutate("binding", source("examples/room_clearing/room_clearing.bind.json"), kJsonAlphabet,
         [&model](const std::string& t) {
           return errorOf(mforge::cdl::readBinding(t, "b.json", model.actions, model.observations));
         }, 8);
}

TEST(ReaderMutation, CdlMissions) {
  for (const char* file : {"bench/missions/goto_cbr.cdl", "examples/intercept/intercept_qlearn.cdl",
                           "examples/room_clearing/room_clearing.cdl"}) {
    mutate(file, source(file), "0123456789.-{}[]()<>,;=%$|\" \nabceiloprstuGTF",
           [](const std::string& t) { return errorOf(mforge::cdl::loadMissionText(t, "m.cdl")); }, 9);
  }
}

}  // namespace
