// write_ply (datasets/cloud3d.hpp): a binary little-endian PLY of float
// coordinates and normals, as RPly and PCL write them, for external commands.
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include "datasets/cloud3d.hpp"

namespace fb {

std::string encode_ply(const Cloud& c, bool normals, const std::string& comment) {
  static_assert(sizeof(float) == 4, "PLY float is 4 bytes");
  normals = normals && c.has_normals();
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment " + comment + "\nelement vertex " +
                    std::to_string(c.size()) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  out += "end_header\n";
  const size_t per = normals ? 6 : 3;
  size_t at = out.size();
  out.resize(at + per * 4 * c.size());
  float row[6];
  for (size_t i = 0; i < c.size(); ++i) {
    for (int k = 0; k < 3; ++k) row[k] = c.points[i][k];
    if (normals)
      for (int k = 0; k < 3; ++k) row[3 + k] = c.normals[i][k];
    for (size_t k = 0; k < per; ++k) {
      std::uint32_t u;
      std::memcpy(&u, &row[k], 4);
      for (int s = 0; s < 32; s += 8) out[at++] = static_cast<char>(static_cast<unsigned char>(u >> s));
    }
  }
  return out;
}

void write_ply(const std::string& path, const Cloud& c) {
  const std::string bytes = encode_ply(c, true, "written by featbench");
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + path);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace fb
