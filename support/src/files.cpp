#include "mforge/support/files.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <fmt/format.h>

namespace mforge {

Expected<std::string> readFile(const std::string& path, std::size_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    return Error{ErrorCode::kIo, fmt::format("cannot open '{}': {}", path, std::strerror(errno)),
                 SourceLocation{path, 0, 0}};
  }
  if (S_ISDIR(st.st_mode)) {
    return Error{ErrorCode::kIo, fmt::format("'{}' is a directory", path), SourceLocation{path, 0, 0}};
  }
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    return Error{ErrorCode::kBadInput,
                 fmt::format("file is {} bytes, more than the limit of {}", st.st_size, max_bytes),
                 SourceLocation{path, 0, 0}};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Error{ErrorCode::kIo, fmt::format("cannot open '{}'", path), SourceLocation{path, 0, 0}};
  }
  std::string content;
  content.resize(static_cast<std::size_t>(st.st_size));
  in.read(content.data(), static_cast<std::streamsize>(content.size()));
  content.resize(static_cast<std::size_t>(in.gcount()));
  return content;
}

Expected<void> writeFileAtomic(const std::string& path, const std::string& content) {
  std::string tmp = fmt::format("{}.tmp.{}", path, ::getpid());
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr) {
      return Error{ErrorCode::kIo, fmt::format("cannot write '{}': {}", path, std::strerror(errno)),
                   SourceLocation{path, 0, 0}};
    }
    bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
    ok = (std::fclose(f) == 0) && ok;
    if (!ok) {
      std::remove(tmp.c_str());
      return Error{ErrorCode::kIo, fmt::format("short write to '{}'", path), SourceLocation{path, 0, 0}};
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return Error{ErrorCode::kIo, fmt::format("cannot rename onto '{}': {}", path, std::strerror(errno)),
                 SourceLocation{path, 0, 0}};
  }
  return {};
}

bool sameFile(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

}  // namespace mforge
