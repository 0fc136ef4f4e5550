#include "harness/tasks/input_guard.hpp"

#include <cstring>
#include <mutex>

#include "datasets/cloud3d.hpp"

namespace fb {
namespace {

// A 64-bit multiply-rotate hash over 8-byte words in four independent lanes
// (so the multiplies overlap: about 4x the speed of one chain; bench
// BM_ContentHash). Enough to notice any change, not meant to resist an adversary.
struct Hasher {
  std::uint64_t h = 0x9E3779B97F4A7C15ull;
  static std::uint64_t rotl(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
  static std::uint64_t lane(std::uint64_t x, std::uint64_t w) { return rotl((x ^ w) * 0x9E3779B97F4A7C15ull, 31); }
  void word(std::uint64_t w) {
    h ^= w + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    h *= 0xFF51AFD7ED558CCDull;
    h ^= h >> 33;
  }
  void bytes(const void* p, size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    std::uint64_t l[4] = {h, h ^ 0xC2B2AE3D27D4EB4Full, h ^ 0x165667B19E3779F9ull, h ^ 0x27D4EB2F165667C5ull};
    size_t i = 0;
    for (; i + 32 <= n; i += 32) {
      std::uint64_t w[4];
      std::memcpy(w, c + i, 32);
      for (int k = 0; k < 4; ++k) l[k] = lane(l[k], w[k]);
    }
    for (int k = 0; k < 4; ++k) word(l[k]);
    for (; i + 8 <= n; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, c + i, 8);
      word(w);
    }
    std::uint64_t tail = 0;
    std::memcpy(&tail, c + i, n - i);
    word(tail ^ (static_cast<std::uint64_t>(n) << 56));
  }
};

std::mutex g_mu;
std::string g_violation;

}  // namespace

std::uint64_t content_hash(const cv::Mat& m) {
  Hasher h;
  h.word(static_cast<std::uint64_t>(m.type()));
  h.word((static_cast<std::uint64_t>(m.rows) << 32) | static_cast<std::uint32_t>(m.cols));
  if (m.empty() || m.dims > 2) {
    if (!m.empty()) h.bytes(m.data, m.total() * m.elemSize());  // n-d mats here are continuous
    return h.h;
  }
  const size_t row_bytes = static_cast<size_t>(m.cols) * m.elemSize();
  for (int y = 0; y < m.rows; ++y) h.bytes(m.ptr(y), row_bytes);
  return h.h;
}

std::uint64_t content_hash(const Cloud& c) {
  Hasher h;
  h.word(c.points.size());
  h.word(c.normals.size());
  if (!c.points.empty()) h.bytes(c.points.data(), c.points.size() * sizeof(c.points[0]));
  if (!c.normals.empty()) h.bytes(c.normals.data(), c.normals.size() * sizeof(c.normals[0]));
  return h.h;
}

void InputGuard::check() const {
  if (check_() == hash_) return;
  const std::string msg = who_ + " wrote into its input (inputs are shared and read-only; a featbench bug)";
  {
    std::lock_guard<std::mutex> lock(g_mu);
    if (g_violation.empty()) g_violation = msg;
  }
  throw InputModified(msg);
}

std::string input_violation() {
  std::lock_guard<std::mutex> lock(g_mu);
  return g_violation;
}

void reset_input_violation() {
  std::lock_guard<std::mutex> lock(g_mu);
  g_violation.clear();
}

}  // namespace fb
