// Reading and writing POMDP models: Cassandra `.POMDP` (the complete grammar, ALGORITHMS §5),
// SARSOP's factored `.pomdpx` (flattened on reading) and mforge's own JSON.
//
// Every reader reports malformed input as an Error with `file:line:col` (or, for a row that does not
// sum to 1, the action and state it belongs to); declared sizes are checked against the limits in
// model.hpp before anything is allocated. Writers are deterministic: the same model gives the same
// bytes, and reading what a writer wrote gives an equal model (approxEqual with tolerance 0).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "mforge/pomdp/model.hpp"
#include "mforge/support/error.hpp"

namespace mforge::pomdp {

enum class ModelFormat { kCassandra, kPomdpx, kJson };

// Accepts "pomdp" | "cassandra" | "pomdpx" | "json"; also guesses from a path's extension
// (.POMDP/.pomdp, .pomdpx/.xml, .json).
Expected<ModelFormat> formatFromName(std::string_view name_or_path);

// Non-fatal remarks a reader made (e.g. `values: rewards` accepted as `reward`).
struct ReadNotes {
  std::vector<Error> warnings;
};

Expected<Model> readCassandra(std::string_view text, const std::string& filename, ReadNotes* notes = nullptr);
Expected<Model> readPomdpx(std::string_view text, const std::string& filename, ReadNotes* notes = nullptr);
Expected<Model> readModelJson(std::string_view text, const std::string& filename, ReadNotes* notes = nullptr);

// Reads a file, choosing the reader from its extension (content sniffing when the extension is unknown).
Expected<Model> readModelFile(const std::string& path, ReadNotes* notes = nullptr);

std::string writeCassandra(const Model& model);
std::string writePomdpx(const Model& model);
std::string writeModelJson(const Model& model);
std::string writeModel(const Model& model, ModelFormat format);

}  // namespace mforge::pomdp
