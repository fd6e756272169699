#pragma once
// Every result file is written under a temporary name (NAME.tmp) and renamed
// into place: a reader, or a rerun deciding what to keep, never sees half a
// file. A failed write names the file and its cause (write_failure.hpp) and
// leaves no temporary behind.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "common/write_failure.hpp"

namespace cvd {

// Renames the finished temporary `tmp` to `path`.
inline void commit_temporary(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write: cannot rename " + tmp + " into place (" + std::strerror(err) + ")");
  }
}

// Streams a file: body(f) writes it to the temporary through `f`.
template <typename WriteBody>
void write_atomically(const std::string& path, WriteBody&& body) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(write_failure(tmp, errno));
  errno = 0;
  try {
    body(f);
  } catch (...) {
    std::fclose(f);
    std::remove(tmp.c_str());
    throw;
  }
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  if (std::fclose(f) != 0 || failed) {
    const int cause = failed ? err : errno;
    std::remove(tmp.c_str());
    throw std::runtime_error(write_failure(tmp, cause));
  }
  commit_temporary(tmp, path);
}

// `text` as the whole file.
inline void write_text_atomically(const std::string& path, const std::string& text) {
  write_atomically(path, [&](std::FILE* f) { std::fwrite(text.data(), 1, text.size(), f); });
}

}  // namespace cvd
