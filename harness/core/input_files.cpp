#include "harness/core/input_files.hpp"

#include <sys/stat.h>

#include <map>
#include <mutex>
#include <set>
#include <utility>

#include "harness/core/sha256.hpp"

namespace fb {
namespace {

struct Inputs {
  std::mutex m;
  std::map<std::string, std::pair<long long, std::string>> files;  // path -> (bytes, sha256)
  std::set<std::pair<std::string, std::string>> roots;             // (dataset, root)
};
Inputs& inputs() {
  static Inputs i;
  return i;
}

}  // namespace

void note_input_file(const std::string& path) {
  Inputs& in = inputs();
  {
    std::lock_guard<std::mutex> lock(in.m);
    if (in.files.count(path)) return;
  }
  // Hashed outside the lock: two threads may hash the same file once each.
  const std::string sha = sha256_file(path);
  struct stat st;
  const long long bytes = ::stat(path.c_str(), &st) == 0 ? static_cast<long long>(st.st_size) : -1;
  std::lock_guard<std::mutex> lock(in.m);
  in.files.emplace(path, std::make_pair(bytes, sha));
}

void note_input_root(const std::string& dataset, const std::string& root) {
  Inputs& in = inputs();
  std::lock_guard<std::mutex> lock(in.m);
  in.roots.emplace(dataset, root);
}

nlohmann::json input_files_json() {
  Inputs& in = inputs();
  std::lock_guard<std::mutex> lock(in.m);
  nlohmann::json files = nlohmann::json::array(), roots = nlohmann::json::array();
  for (const auto& [path, v] : in.files) files.push_back({{"path", path}, {"bytes", v.first}, {"sha256", v.second}});
  for (const auto& [d, r] : in.roots) roots.push_back({{"dataset", d}, {"root", r}});
  return {{"files", files}, {"roots", roots}};
}

void reset_input_files() {
  Inputs& in = inputs();
  std::lock_guard<std::mutex> lock(in.m);
  in.files.clear();
  in.roots.clear();
}

}  // namespace fb
