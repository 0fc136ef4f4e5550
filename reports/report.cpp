#include "reports/report.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "harness/errors.hpp"

namespace fb {

size_t sanitise_non_finite(json& j) {
  size_t n = 0;
  if (j.is_number_float()) {
    if (!std::isfinite(j.get<double>())) {
      j = nullptr;
      return 1;
    }
  } else if (j.is_object() || j.is_array()) {
    for (auto& v : j) n += sanitise_non_finite(v);
  }
  return n;
}

void write_json_atomic(const std::string& path, const json& j) { write_text_atomic(path, j.dump(1) + "\n"); }

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot write file (" + std::strerror(errno) + ")");
  size_t off = 0;
  while (off < text.size()) {
    const ssize_t w = ::write(fd, text.data() + off, text.size() - off);
    if (w < 0) {
      const int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error(path + ": cannot write file (" + std::strerror(e) + ")");
    }
    off += static_cast<size_t>(w);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": cannot flush file");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename file into place (" + std::strerror(e) + ")");
  }
}

json read_report(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot read report");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(path, std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("schema_version")) throw InputError(path, "not a featbench report (no schema_version)");
  if (!j["schema_version"].is_number_integer() || j["schema_version"].get<int>() != kReportSchemaVersion)
    throw InputError(path, "schema_version " + j["schema_version"].dump() + " is not supported (expected " +
                               std::to_string(kReportSchemaVersion) + ")");
  return j;
}

}  // namespace fb
