#include "harness/app/plugins.hpp"

#include <dlfcn.h>
#include <sys/stat.h>

#include <climits>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "harness/app/suite.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/plugin.hpp"
#include "harness/core/sha256.hpp"
#include "harness/core/util.hpp"

namespace fb {
namespace {

bool is_file(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string dir_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// A bare name: the file itself if it exists, else $FEATBENCH_PLUGIN_PATH.
std::string find_plugin(const std::string& spec, const std::string& where) {
  if (spec.find('/') != std::string::npos || is_file(spec)) {
    if (!is_file(spec)) throw InputError(where, "plugin " + spec + ": no such file");
    return spec;
  }
  const char* env = std::getenv("FEATBENCH_PLUGIN_PATH");
  const std::string path = env ? env : "";
  std::string searched;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    for (const std::string& name : {spec, "lib" + spec + ".so", spec + ".so"}) {
      const std::string p = dir + "/" + name;
      if (is_file(p)) return p;
    }
    searched += (searched.empty() ? "" : ":") + dir;
  }
  throw InputError(where, "plugin " + spec + ": not found (" +
                              (searched.empty() ? std::string("not a file, and $FEATBENCH_PLUGIN_PATH is empty")
                                                : "not a file, nor in $FEATBENCH_PLUGIN_PATH=" + searched) +
                              ")");
}

std::string real_path(const std::string& p) {
  char buf[PATH_MAX];
  return ::realpath(p.c_str(), buf) ? std::string(buf) : p;
}

}  // namespace

json load_plugin(const std::string& spec, const std::string& where, Registry& reg) {
  const std::string file = real_path(find_plugin(spec, where));
  for (const auto& p : reg.plugins())
    if (p.value("path", std::string()) == file) return p;
  // RTLD_LOCAL: the plugin's own symbols stay its own; featbench's (from
  // libfeatbench.so, already loaded) resolve as for any library.
  void* h = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = ::dlerror();
    throw InputError(file, std::string("cannot load plugin: ") + (e ? e : "dlopen failed"));
  }
  using AbiFn = int (*)();
  using RegisterFn = void (*)(Registry*);
  auto abi = reinterpret_cast<AbiFn>(::dlsym(h, FEATBENCH_PLUGIN_ABI_SYMBOL));
  auto add = reinterpret_cast<RegisterFn>(::dlsym(h, FEATBENCH_PLUGIN_REGISTER_SYMBOL));
  if (!abi || !add) {
    ::dlclose(h);
    throw InputError(file, std::string("not a featbench plugin: it exports no ") +
                               (abi ? FEATBENCH_PLUGIN_REGISTER_SYMBOL : FEATBENCH_PLUGIN_ABI_SYMBOL) +
                               " (define it with FEATBENCH_PLUGIN, harness/core/plugin.hpp)");
  }
  const int v = abi();
  if (v != FEATBENCH_ABI_VERSION) {
    ::dlclose(h);
    throw InputError(file, "plugin built for featbench plugin ABI " + std::to_string(v) + ", this featbench " +
                               FEATBENCH_VERSION_STRING + " has ABI " + std::to_string(FEATBENCH_ABI_VERSION) +
                               ": rebuild it against this featbench");
  }
  // Never dlclose'd: its factories and vtables live as long as the registry.
  std::vector<std::string> added;
  try {
    added = reg.add_from("plugin:" + file, [&](Registry& r) { add(&r); });
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(file, std::string("plugin registration failed: ") + e.what());
  }
  if (added.empty()) throw InputError(file, "plugin registered no component");
  json info{{"path", file}, {"sha256", sha256_file(file)}, {"abi", v}, {"components", added}};
  reg.note_plugin(info);
  return info;
}

std::vector<std::pair<std::string, std::string>> suite_plugin_list(const std::string& suite_path) {
  std::ifstream in(suite_path);
  if (!in) throw InputError(suite_path, "cannot read suite file");
  std::stringstream ss;
  ss << in.rdbuf();
  json j;
  try {
    j = parse_json_document(ss.str(), kMaxSuiteDepth);
  } catch (const InputError& e) {
    throw InputError(suite_path, e.what());
  }
  std::vector<std::pair<std::string, std::string>> out;
  if (!j.is_object() || !j.contains("plugins")) return out;
  const json& ps = j["plugins"];
  if (!ps.is_array()) throw InputError(suite_path, "$.plugins: expected an array of plugin files, got " + ps.dump());
  const std::string dir = dir_of(suite_path);
  for (size_t i = 0; i < ps.size(); ++i) {
    const std::string where = suite_path + ": $.plugins[" + std::to_string(i) + "]";
    if (!ps[i].is_string() || ps[i].get<std::string>().empty())
      throw InputError(where, "expected a plugin file name, got " + ps[i].dump());
    std::string p = ps[i].get<std::string>();
    const bool bare = p.find('/') == std::string::npos;
    if (p[0] != '/' && (!bare || is_file(dir + p))) p = dir + p;
    out.emplace_back(p, where);
  }
  return out;
}

}  // namespace fb
