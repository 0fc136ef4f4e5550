// write_ply (datasets/cloud3d.hpp): a binary little-endian PLY of float
// coordinates and normals, as RPly and PCL write them, for external commands.
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "datasets/cloud3d.hpp"

namespace fb {

void write_ply(const std::string& path, const Cloud& c) {
  static_assert(sizeof(float) == 4, "PLY float is 4 bytes");
  const bool normals = c.has_normals();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "ply\nformat binary_little_endian 1.0\ncomment written by featbench\nelement vertex " << c.size()
      << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
  out << "end_header\n";
  const size_t per = normals ? 6 : 3;
  std::vector<float> row(per);
  std::vector<unsigned char> buf(per * 4 * c.size());
  unsigned char* p = buf.data();
  for (size_t i = 0; i < c.size(); ++i) {
    for (int k = 0; k < 3; ++k) row[k] = c.points[i][k];
    if (normals)
      for (int k = 0; k < 3; ++k) row[3 + k] = c.normals[i][k];
    for (size_t k = 0; k < per; ++k) {
      std::uint32_t u;
      std::memcpy(&u, &row[k], 4);
      *p++ = static_cast<unsigned char>(u), *p++ = static_cast<unsigned char>(u >> 8);
      *p++ = static_cast<unsigned char>(u >> 16), *p++ = static_cast<unsigned char>(u >> 24);
    }
  }
  out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
  out.flush();
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace fb
