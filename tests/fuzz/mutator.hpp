#pragma once
// A deterministic input mutator for the fuzz suite: the same seed gives the
// same mutations on every machine (SplitMix64, no std:: distributions, whose
// results the standard leaves to the library). Text mutations work on
// tokens and lines (numeric extremes, duplicate and unknown keys, huge
// strings); byte mutations on raw bytes (bit flips, inserts, deletes,
// truncation, extreme 8-byte words), optionally resealing the checksum of a
// cvd binary file so that the mutation reaches the reader's structure checks.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "dem/binary_file.hpp"

namespace cvd::fuzz {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform enough in [0, n) for n far below 2^64; 0 when n == 0.
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
  bool chance(unsigned percent) { return below(100) < percent; }

 private:
  std::uint64_t state_;
};

// What a mutation did, for the failure report.
struct Mutation {
  std::string data;
  std::string description;
};

inline const std::vector<std::string>& numeric_extremes() {
  static const std::vector<std::string> v = {
      "0",          "-1",         "1e308",      "-1e308",     "1e-308",     "nan",
      "inf",        "-inf",       "+inf",       "-0",         "1e999",      "9223372036854775807",
      "9223372036854775808",      "-9223372036854775809",     "18446744073709551616",
      "4294967296", "4294967297", "2147483648", "4611686018427387904",       "0.5",
      "1e-20",      "3.5e9",      "-2147483649", "1_000",     "0x7fffffff", "1e400",
      "2.2250738585072014e-308",  "NaN",        "1.7976931348623157e308"};
  return v;
}

inline bool is_number_char(char c) {
  return (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E';
}

// Start and length of every numeric token (a digit run with its sign, dot and exponent).
inline std::vector<std::pair<std::size_t, std::size_t>> numeric_tokens(const std::string& s) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t k = 0; k < s.size();) {
    if (s[k] >= '0' && s[k] <= '9') {
      std::size_t b = k;
      while (b > 0 && (s[b - 1] == '-' || s[b - 1] == '+' || s[b - 1] == '.')) --b;
      std::size_t e = k;
      while (e < s.size() && is_number_char(s[e])) ++e;
      // An identifier's digits (layer_2, c_pair_ids[1]) are part of a name, not a number.
      const bool in_name = b > 0 && (std::isalpha(static_cast<unsigned char>(s[b - 1])) || s[b - 1] == '_');
      if (!in_name) out.emplace_back(b, e - b);
      k = e;
    } else {
      ++k;
    }
  }
  return out;
}

inline std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> lines;
  std::size_t b = 0;
  while (b <= s.size()) {
    const std::size_t e = s.find('\n', b);
    if (e == std::string::npos) {
      if (b < s.size()) lines.push_back(s.substr(b));
      break;
    }
    lines.push_back(s.substr(b, e - b));
    b = e + 1;
  }
  return lines;
}

inline std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}
  Rng& rng() { return rng_; }

  // One to three text mutations.
  Mutation text(const std::string& in) {
    Mutation m{in, ""};
    const std::size_t n = 1 + rng_.below(3);
    for (std::size_t k = 0; k < n; ++k) {
      if (!m.description.empty()) m.description += "; ";
      m.description += text_once(m.data);
    }
    return m;
  }

  // One to three byte mutations; with `reseal`, a cvd binary file's trailing
  // FNV-1a checksum is recomputed afterwards (dem/binary_file.hpp).
  Mutation bytes(const std::string& in, bool reseal) {
    Mutation m{in, ""};
    const std::size_t n = 1 + rng_.below(3);
    for (std::size_t k = 0; k < n; ++k) {
      if (!m.description.empty()) m.description += "; ";
      m.description += bytes_once(m.data, reseal);
    }
    if (reseal && m.data.size() >= 16) {
      const std::vector<char> buf(m.data.begin(), m.data.end());
      const std::uint64_t sum = dem::binary_file::fnv1a(buf, 0, buf.size() - 8);
      std::memcpy(m.data.data() + m.data.size() - 8, &sum, 8);
      m.description += "; checksum resealed";
    }
    return m;
  }

 private:
  std::string text_once(std::string& s) {
    auto lines = split_lines(s);
    const auto tokens = numeric_tokens(s);
    switch (rng_.below(12)) {
      case 0:
      case 1:
      case 2: {  // a number becomes an extreme
        if (tokens.empty()) break;
        const auto [b, len] = tokens[rng_.below(tokens.size())];
        const std::string& v = numeric_extremes()[rng_.below(numeric_extremes().size())];
        s.replace(b, len, v);
        return "number at byte " + std::to_string(b) + " -> " + v;
      }
      case 3: {  // a line twice (a duplicate key, a duplicate row)
        if (lines.empty()) break;
        const std::size_t k = rng_.below(lines.size());
        lines.insert(lines.begin() + static_cast<long>(k), lines[k]);
        s = join_lines(lines);
        return "line " + std::to_string(k + 1) + " duplicated";
      }
      case 4: {  // an unknown key, section or column
        static const char* unknown[] = {"unknown_key = 1", "[no_such_section]", "n = 3", "layers = 2",
                                        "\"\" = 1", "a.b.c = 1", "x,y,z", "{\"unknown\": 1}", "ITEM: ATOMS id"};
        const std::size_t k = rng_.below(lines.size() + 1);
        const char* u = unknown[rng_.below(sizeof unknown / sizeof *unknown)];
        lines.insert(lines.begin() + static_cast<long>(k), u);
        s = join_lines(lines);
        return std::string("line '") + u + "' inserted before line " + std::to_string(k + 1);
      }
      case 5: {  // a huge string in place of a token
        const std::size_t at = rng_.below(s.size() + 1);
        const std::size_t size = rng_.chance(50) ? 70000 : 300;
        const char fill = "a9\"[,"[rng_.below(5)];
        s.insert(at, std::string(size, fill));
        return std::to_string(size) + " x '" + fill + "' inserted at byte " + std::to_string(at);
      }
      case 6: {  // a line deleted
        if (lines.empty()) break;
        const std::size_t k = rng_.below(lines.size());
        lines.erase(lines.begin() + static_cast<long>(k));
        s = join_lines(lines);
        return "line " + std::to_string(k + 1) + " deleted";
      }
      case 7: {  // two lines swapped
        if (lines.size() < 2) break;
        const std::size_t a = rng_.below(lines.size()), b = rng_.below(lines.size());
        std::swap(lines[a], lines[b]);
        s = join_lines(lines);
        return "lines " + std::to_string(a + 1) + " and " + std::to_string(b + 1) + " swapped";
      }
      case 8: {  // cut at a line boundary
        if (lines.empty()) break;
        const std::size_t k = rng_.below(lines.size());
        lines.resize(k);
        s = join_lines(lines);
        return "cut after line " + std::to_string(k);
      }
      default:
        return bytes_once(s, false);
    }
    return bytes_once(s, false);
  }

  std::string bytes_once(std::string& s, bool keep_tail) {
    // With keep_tail the last 8 bytes (the checksum, resealed later) and the
    // 8-byte magic are left alone.
    const std::size_t lo = keep_tail ? std::min<std::size_t>(8, s.size()) : 0;
    const std::size_t hi = keep_tail && s.size() >= 16 ? s.size() - 8 : s.size();
    const std::size_t span = hi > lo ? hi - lo : 0;
    switch (rng_.below(6)) {
      case 0: {  // bit flip
        if (span == 0) break;
        const std::size_t at = lo + rng_.below(span);
        const int bit = static_cast<int>(rng_.below(8));
        s[at] = static_cast<char>(s[at] ^ (1 << bit));
        return "bit " + std::to_string(bit) + " of byte " + std::to_string(at) + " flipped";
      }
      case 1: {  // byte inserted
        const std::size_t at = lo + rng_.below(span + 1);
        const char c = static_cast<char>(rng_.below(256));
        s.insert(s.begin() + static_cast<long>(at), c);
        return "byte " + std::to_string(static_cast<unsigned char>(c)) + " inserted at " + std::to_string(at);
      }
      case 2: {  // bytes deleted
        if (span == 0) break;
        const std::size_t at = lo + rng_.below(span);
        const std::size_t len = std::min<std::size_t>(1 + rng_.below(16), hi - at);
        s.erase(at, len);
        return std::to_string(len) + " bytes deleted at " + std::to_string(at);
      }
      case 3: {  // truncated
        const std::size_t at = rng_.below(s.size() + 1);
        if (keep_tail) break;  // a resealed file keeps its length
        s.resize(at);
        return "truncated to " + std::to_string(at) + " bytes";
      }
      case 4: {  // an 8-byte word becomes an extreme integer or double
        if (span < 8) break;
        static const std::uint64_t words[] = {0,
                                              ~0ULL,
                                              1ULL << 63,
                                              (1ULL << 63) - 1,
                                              1ULL << 31,
                                              1ULL << 32,
                                              0x7ff8000000000000ULL,  // nan
                                              0x7ff0000000000000ULL,  // inf
                                              0x7fefffffffffffffULL,  // largest double
                                              3,
                                              1ULL << 40};
        const std::size_t at = lo + (rng_.below(span - 7) & ~std::size_t{7});
        const std::uint64_t w = words[rng_.below(sizeof words / sizeof *words)];
        std::memcpy(s.data() + at, &w, 8);
        return "8 bytes at " + std::to_string(at) + " -> 0x" + hex(w);
      }
      default: {  // a chunk duplicated
        if (span == 0) break;
        const std::size_t at = lo + rng_.below(span);
        const std::size_t len = std::min<std::size_t>(1 + rng_.below(64), hi - at);
        s.insert(at, s.substr(at, len));
        return std::to_string(len) + " bytes at " + std::to_string(at) + " duplicated";
      }
    }
    // Nothing to do for this choice on this input: flip a bit anywhere.
    if (s.empty()) {
      s = "\x01";
      return "empty input -> one byte";
    }
    const std::size_t at = rng_.below(s.size());
    s[at] = static_cast<char>(s[at] ^ 1);
    return "bit 0 of byte " + std::to_string(at) + " flipped";
  }

  static std::string hex(std::uint64_t w) {
    static const char* digits = "0123456789abcdef";
    std::string out(16, '0');
    for (int k = 15; k >= 0; --k, w >>= 4) out[static_cast<std::size_t>(k)] = digits[w & 15];
    return out;
  }

  Rng rng_;
};

}  // namespace cvd::fuzz
