// Provenance: the only translation unit that includes PCL and CGAL headers in
// the foundation (for their version macros only). A part not built
// (FEATBENCH_WITH_PCL=OFF, ...) has the version null.
#include "harness/core/build_options.hpp"
#if FB_BUILT(CGAL)
#include <CGAL/version.h>
#endif
#include <Eigen/Core>
#include <opencv2/core/version.hpp>
#include <oneapi/tbb/version.h>
#if FB_BUILT(PCL)
#include <pcl/pcl_config.h>
#endif
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

#include "harness/core/build_info.hpp"
#include "reports/report.hpp"

namespace fb {
namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto c = line.find(':');
      if (c != std::string::npos) return line.substr(line.find_first_not_of(" \t", c + 1));
    }
  return "unknown";
}

std::string run_command(const std::string& cmd) {
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    ::pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

}  // namespace

json provenance(std::uint64_t seed, int threads, int repetitions, const std::string& suite_hash,
                const std::string& start, const std::string& end) {
  // The commit of the source tree the binary was built from, read now (the
  // configure-time value goes stale after new commits); dirty when the tree
  // has uncommitted changes.
  const std::string src = FB_SOURCE_DIR;
  std::string commit = run_command("git -C '" + src + "' rev-parse HEAD 2>/dev/null");
  bool dirty = false;
  if (commit.empty()) commit = build_git_commit();
  else dirty = !run_command("git -C '" + src + "' status --porcelain --untracked-files=no 2>/dev/null").empty();
  char host[256] = "unknown";
  ::gethostname(host, sizeof host - 1);
  return json{{"featbench_version", featbench_version()},
              {"git_commit", commit},
              {"git_dirty", dirty},
              {"build",
               {{"type", build_type()},
                {"compiler", build_compiler()},
                {"cxx_flags", build_cxx_flags()},
                {"configured_commit", build_git_commit()}}},
              {"machine",
               {{"cpu_model", cpu_model()},
                {"hardware_threads", static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN))},
                {"hostname", host}}},
              {"libraries",
               {{"opencv", CV_VERSION},
#if FB_BUILT(PCL)
                {"pcl", PCL_VERSION_PRETTY},
#else
                {"pcl", nullptr},
#endif
#if FB_BUILT(CGAL)
                {"cgal", CGAL_VERSION_STR},
#else
                {"cgal", nullptr},
#endif
                {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                              std::to_string(EIGEN_MINOR_VERSION)},
                {"tbb", TBB_VERSION_STRING},
                {"nlohmann_json", std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                                      std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                                      std::to_string(NLOHMANN_JSON_VERSION_PATCH)}}},
              {"threads", threads},
              {"repetitions", repetitions},
              {"seed", seed},
              {"suite_hash", suite_hash},
              {"start_time", start},
              {"end_time", end}};
}

}  // namespace fb
