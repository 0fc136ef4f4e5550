#pragma once
// SHA-256 (FIPS 180-4), for provenance: the plugins a run loaded, and the
// input files it read, so two reports can be checked to be on the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>

namespace fb {

class Sha256 {
 public:
  Sha256();
  void update(const void* data, size_t n);
  // Lower-case hex of the digest; the object is spent afterwards.
  std::string hex();

 private:
  void block(const unsigned char* p);
  std::uint32_t h_[8];
  unsigned char buf_[64];
  size_t fill_ = 0;
  std::uint64_t bytes_ = 0;
};

std::string sha256_hex(const std::string& data);
// Of a file's bytes; throws InputError naming the file when it cannot be read.
std::string sha256_file(const std::string& path);

}  // namespace fb
