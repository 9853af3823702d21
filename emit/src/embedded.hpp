// The files embedded into the emit library at build time (emit/cmake/embed_files.cmake): the runtime's
// headers and sources under their repository paths ("runtime/src/executor.cpp"), and the templates of
// the emitted project as "template/<name>".
#pragma once

#include <string>
#include <vector>

namespace mforge::emit {

struct EmbeddedFile {
  std::string path;
  std::string content;
};

const std::vector<EmbeddedFile>& embeddedFiles();

}  // namespace mforge::emit
