#include <fmt/format.h>

#include "cli.hpp"
#include "mforge/support/files.hpp"

namespace mforge::cli {

Expected<void> writeArtifact(const std::string& path, const std::string& content,
                             const std::vector<std::string>& inputs) {
  for (const auto& in : inputs) {
    if (sameFile(path, in)) {
      return Error{ErrorCode::kUsage, fmt::format("refusing to overwrite input '{}'", in), {}};
    }
  }
  return writeFileAtomic(path, content);
}

}  // namespace mforge::cli
