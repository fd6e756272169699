#pragma once
// The framing shared by the binary state files (snapshots, checkpoints):
// the payload is assembled in memory, closed by an FNV-1a checksum over
// everything before it, written to PATH.tmp and renamed; a reader loads the
// whole file, refuses it unless the magic and the checksum match, and checks
// every count against the bytes left before it allocates anything. So a
// truncated or bit-flipped file is refused, never half-read.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "common/write_failure.hpp"

namespace cvd::dem::binary_file {

// FNV-1a: cheap, and enough to catch truncation and bit rot.
inline std::uint64_t fnv1a(const std::vector<char>& bytes, std::size_t begin, std::size_t end) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t k = begin; k < end; ++k) {
    h ^= static_cast<unsigned char>(bytes[k]);
    h *= 1099511628211ULL;
  }
  return h;
}

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    buf.insert(buf.end(), p, p + sizeof(T));
  }
  template <typename T>
  void put_array(const std::vector<T>& v) {
    const char* p = reinterpret_cast<const char*>(v.data());
    buf.insert(buf.end(), p, p + v.size() * sizeof(T));
  }
  // The length, then the elements.
  template <typename T>
  void put_sized(const std::vector<T>& v) {
    put(static_cast<std::uint64_t>(v.size()));
    put_array(v);
  }
  // Appends the checksum and writes PATH.tmp, renamed to PATH: PATH is
  // either absent, the previous file or the complete new one.
  template <typename Error>
  void write(const std::string& path) {
    put(fnv1a(buf, 0, buf.size()));
    const std::string tmp = path + ".tmp";
    {
      errno = 0;
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      if (!out.flush() || (out.close(), !out)) {
        const int err = errno;
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw Error(write_failure(tmp, err));
      }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw Error(tmp + ": cannot rename to " + path + " (" + ec.message() + ")");
  }
  std::vector<char> buf;
};

// Reads one file; Error(message) is thrown for everything it refuses;
// `kind` names the file in messages ("snapshot", "checkpoint").
template <typename Error>
class Reader {
 public:
  Reader(const std::string& path, const char* kind, const char (&magic)[8]) : path_(path), kind_(kind) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("cannot open " + kind_ + " file");
    buf.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (buf.size() < sizeof magic + 8 || std::memcmp(buf.data(), magic, sizeof magic) != 0)
      fail("not a cvd " + kind_ + " file");
    std::uint64_t sum;
    std::memcpy(&sum, buf.data() + buf.size() - 8, 8);
    if (fnv1a(buf, 0, buf.size() - 8) != sum) fail(kind_ + " checksum mismatch (truncated or corrupt file)");
    pos = sizeof magic;
  }
  template <typename T>
  T get() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, buf.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  template <typename T>
  void get_array(std::vector<T>& v, std::uint64_t n) {
    need(n, sizeof(T));
    v.resize(n);
    std::memcpy(v.data(), buf.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
  }
  template <typename T>
  std::vector<T> get_sized() {
    std::vector<T> v;
    get_array(v, get<std::uint64_t>());
    return v;
  }
  // n records of `bytes` each must fit in what is left before the checksum.
  void need(std::uint64_t n, std::uint64_t bytes = 1) const {
    const std::uint64_t left = buf.size() - 8 - pos;
    if (bytes != 0 && n > left / bytes) fail("truncated " + kind_ + " file");
  }
  // The payload must end exactly at the checksum.
  void finish() const {
    if (pos != buf.size() - 8) fail("trailing bytes in " + kind_ + " file");
  }
  [[noreturn]] void fail(const std::string& what) const { throw Error(path_ + ": " + what); }

  std::vector<char> buf;
  std::size_t pos = 0;

 private:
  std::string path_, kind_;
};

}  // namespace cvd::dem::binary_file
