#pragma once
// File-name parts of a '/'-separated path, as the datasets, feature files and
// commands name things ("a/b/graf1.png": dir "a/b", base "graf1.png", stem "graf1").
#include <string>

namespace fb {

// The folder: "." when there is none, "/" for a file at the root.
inline std::string path_dir(const std::string& p) {
  const auto slash = p.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : p.substr(0, slash);
}
inline std::string path_base(const std::string& p) {
  const auto slash = p.find_last_of('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}
// The base without its last extension (a leading dot is not an extension: ".x" stays ".x").
inline std::string path_stem(const std::string& p) {
  const std::string base = path_base(p);
  const auto dot = base.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

}  // namespace fb
