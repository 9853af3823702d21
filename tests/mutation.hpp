// Deterministic mutations of a text, for the readers' robustness tests: the same seed gives the same
// mutants on every machine.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "mforge/support/splitmix.hpp"

namespace mforge::testing {

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  // `text` after `edits` random edits: a byte replaced by one of `alphabet`, a span of up to 8 bytes
  // deleted, a byte of `alphabet` inserted, a span of up to 16 bytes duplicated in place, or (rarely)
  // everything after a point dropped.
  std::string operator()(std::string text, int edits, std::string_view alphabet) {
    for (int k = 0; k < edits && !text.empty(); ++k) {
      const std::size_t at = below(text.size());
      const char c = alphabet.empty() ? static_cast<char>(below(256)) : alphabet[below(alphabet.size())];
      switch (below(9)) {
        case 0: case 1: case 2: text[at] = c; break;
        case 3: case 4: text.erase(at, 1 + below(8)); break;
        case 5: case 6: text.insert(text.begin() + static_cast<std::ptrdiff_t>(at), c); break;
        case 7: text.insert(at, text.substr(at, 1 + below(16))); break;
        default: text.resize(at); break;
      }
    }
    return text;
  }

 private:
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(rng_.next() % n); }
  SplitMix64 rng_;
};

// Mutants per reader: `fallback`, or MFORGE_MUTATIONS from the environment for a longer local run
// (e.g. under -DMFORGE_SANITIZE=ON).
inline int mutationCount(int fallback) {
  const char* env = std::getenv("MFORGE_MUTATIONS");
  const long n = env ? std::strtol(env, nullptr, 10) : 0;
  return n > 0 && n <= 10'000'000 ? static_cast<int>(n) : fallback;
}

}  // namespace mforge::testing
