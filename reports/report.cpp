#include "reports/report.hpp"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <dirent.h>
#include <sys/stat.h>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "harness/core/errors.hpp"
#include "reports/report_check.hpp"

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

namespace {

struct OutputPath {
  std::string dir, base;
  bool exists = false;
  mode_t mode = 0644;
};

OutputPath inspect_output(const std::string& path) {
  if (path.empty()) throw std::runtime_error("output path is empty");
  OutputPath o;
  const auto slash = path.rfind('/');
  o.dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  o.base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (o.base.empty() || o.base == "." || o.base == "..") throw std::runtime_error(path + ": not a file name");
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (S_ISLNK(st.st_mode))
      throw std::runtime_error(path + ": is a symbolic link; give the file it points to (featbench replaces the file, "
                                      "it does not write through links)");
    if (!S_ISREG(st.st_mode))
      throw std::runtime_error(path +
                               ": exists and is not a regular file (a device, folder or pipe); refusing to replace it");
    o.exists = true;
    o.mode = st.st_mode & 07777;
  } else if (errno != ENOENT) {
    throw std::runtime_error(path + ": cannot inspect (" + std::string(std::strerror(errno)) + ")");
  }
  struct stat ds {};
  if (::stat(o.dir.c_str(), &ds) != 0 || !S_ISDIR(ds.st_mode))
    throw std::runtime_error(path + ": folder " + o.dir + " does not exist");
  if (::access(o.dir.c_str(), W_OK | X_OK) != 0)
    throw std::runtime_error(path + ": folder " + o.dir + " is not writable");
  return o;
}

// ".<16 hex digits of the name's hash>.featbench-tmp." : the prefix of this path's temporaries.
std::string temp_prefix(const OutputPath& o) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : o.base) h = (h ^ c) * 1099511628211ull;
  char buf[40];
  std::snprintf(buf, sizeof buf, ".%016llx.featbench-tmp.", static_cast<unsigned long long>(h));
  return buf;
}

// Removes temporaries of the same output left by runs that no longer exist (kill -9).
void remove_stale_temporaries(const OutputPath& o, const std::string& prefix) {
  DIR* d = ::opendir(o.dir.c_str());
  if (!d) return;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH)) continue;  // still running
    ::unlink((o.dir + "/" + name).c_str());
  }
  ::closedir(d);
}

}  // namespace

void check_output_path(const std::string& path) { inspect_output(path); }

std::string atomic_temp_path(const std::string& path, long pid) {
  const OutputPath o = inspect_output(path);
  return o.dir + "/" + temp_prefix(o) + std::to_string(pid);
}

void write_text_atomic(const std::string& path, const std::string& text) {
  const OutputPath o = inspect_output(path);
  const std::string prefix = temp_prefix(o);
  remove_stale_temporaries(o, prefix);
  const std::string tmp = o.dir + "/" + prefix + std::to_string(::getpid());  // = atomic_temp_path
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) throw std::runtime_error(path + ": cannot write file (" + std::strerror(errno) + ")");
  size_t off = 0;
  while (off < text.size()) {
    const ssize_t w = ::write(fd, text.data() + off, text.size() - off);
    if (w < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error(path + ": cannot write file (" + std::strerror(e) + ")");
    }
    off += static_cast<size_t>(w);
  }
  // The existing file's mode, or what a new file would get under the umask.
  mode_t mode = o.mode;
  if (!o.exists) {
    const mode_t um = ::umask(0);
    ::umask(um);
    mode = 0644 & ~um;
  }
  if (::fchmod(fd, mode) != 0 || ::fsync(fd) != 0 || ::close(fd) != 0) {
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
  json j = parse_json_file(path, "report");
  if (!j.is_object() || !j.contains("schema_version"))
    throw InputError(path, "not a featbench report (no schema_version)");
  if (!j["schema_version"].is_number_integer() || j["schema_version"].get<long long>() != kReportSchemaVersion)
    throw InputError(path, "$.schema_version: " + describe_value(j["schema_version"]) + " is not supported (expected " +
                               std::to_string(kReportSchemaVersion) + ")");
  validate_report(j, path);
  return j;
}

}  // namespace fb
