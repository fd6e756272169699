#pragma once
// The message for a file that could not be written: the file, then the
// cause from errno, with the causes a user acts on said in words (a full
// disk, a quota, a file-size limit). Shared by every module that writes.
#include <cerrno>
#include <cstring>
#include <string>

namespace cvd {

inline std::string write_failure(const std::string& path, int err) {
  std::string cause;
  switch (err) {
    case ENOSPC: cause = "the disk is full (ENOSPC)"; break;
    case EDQUOT: cause = "the disk quota is used up (EDQUOT)"; break;
    case EFBIG: cause = "the file would exceed the size limit (EFBIG)"; break;
    case 0: cause = "the write failed"; break;
    default: cause = std::strerror(err);
  }
  return path + ": cannot write: " + cause;
}

}  // namespace cvd
