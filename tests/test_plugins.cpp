// Run-time plugins (harness/app/plugins.cpp) through the featbench binary, as
// a user runs them, and the SHA-256 that provenance records for each.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "harness/core/errors.hpp"
#include "harness/core/sha256.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using fbtest::cli;
using fbtest::run_shell;
using nlohmann::json;

namespace {

std::string tmpdir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("fbtest-plugins-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

const char* kSuite = R"({
  "name": "plugin", "seed": 3, "repetitions": 1,
  "tasks": [{"task": "repeatability2d", "label": "rot",
             "detectors": ["shi-tomasi", "harris"],
             "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 160, "height": 120, "kind": "shapes"}},
             "transforms": [{"name": "rotation", "levels": [20]}]}]
})";

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// The last non-empty line of a command's output.
std::string last_line(const std::string& out) {
  std::string s = out;
  while (!s.empty() && s.back() == '\n') s.pop_back();
  const auto nl = s.find_last_of('\n');
  return nl == std::string::npos ? s : s.substr(nl + 1);
}

}  // namespace

// FIPS 180-4's examples, and coreutils' sha256sum on a file.
TEST(Sha256, KnownVectorsAndSha256sum) {
  EXPECT_EQ(fb::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(fb::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(fb::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  const std::string d = tmpdir("sha");
  std::string big;
  for (int i = 0; i < 200000; ++i) big.push_back(static_cast<char>((i * 7919) & 0xff));
  write(d + "/f.bin", big);
  std::string out;
  ASSERT_EQ(run_shell("sha256sum " + d + "/f.bin", &out), 0) << out;
  EXPECT_EQ(fb::sha256_file(d + "/f.bin"), out.substr(0, 64));
  EXPECT_THROW(fb::sha256_file(d + "/missing"), fb::InputError);
}

TEST(Plugins, ListShowsThePluginsComponentsWithTheirOrigin) {
  std::string out;
  ASSERT_EQ(run_shell(cli() + " list --json --kind detector2d --plugin " FB_OWN_PLUGIN " 2>/dev/null", &out), 0) << out;
  const json j = json::parse(out);
  bool found = false;
  for (const auto& c : j["components"])
    if (c["name"] == "shi-tomasi") {
      found = true;
      EXPECT_EQ(c["origin"], "plugin:" + fs::canonical(FB_OWN_PLUGIN).string());
    } else {
      EXPECT_EQ(c["origin"].get<std::string>().rfind("plugin:", 0), std::string::npos) << c["name"];
    }
  EXPECT_TRUE(found);
}

TEST(Plugins, RunRecordsEveryPluginWithItsSha256) {
  const std::string d = tmpdir("run");
  write(d + "/suite.json", kSuite);
  std::string out;
  ASSERT_EQ(run_shell(cli() + " run " + d + "/suite.json --quiet --out " + d + "/r.json --plugin " FB_OWN_PLUGIN, &out),
            0)
      << out;
  const json r = json::parse(fbtest::slurp(d + "/r.json"));
  ASSERT_EQ(r["provenance"]["plugins"].size(), 1u);
  const json& p = r["provenance"]["plugins"][0];
  EXPECT_EQ(p["path"], fs::canonical(FB_OWN_PLUGIN).string());
  ASSERT_EQ(run_shell("sha256sum " FB_OWN_PLUGIN, &out), 0);
  EXPECT_EQ(p["sha256"], out.substr(0, 64));
  EXPECT_EQ(p["components"], json({"detector2d shi-tomasi", "descriptor2d mean-grid"}));
  int ok = 0;
  for (const auto& rec : r["records"])
    if (rec["components"]["detector"]["name"] == "shi-tomasi" && rec["status"] == "ok") {
      ++ok;
      // A Shi-Tomasi corner detector repeats well under a 20 degree rotation
      // of the shapes image (harris, the same kind of detector, measures 0.6-0.9 here).
      EXPECT_GT(rec["metrics"]["repeatability"].get<double>(), 0.3);
    }
  EXPECT_EQ(ok, 1);
}

TEST(Plugins, SuitePluginsAreRelativeToTheSuiteAndSearchPathFindsBareNames) {
  const std::string d = tmpdir("suite");
  fs::create_directories(d + "/lib");
  fs::copy_file(FB_OWN_PLUGIN, d + "/lib/libown.so");
  json s = json::parse(kSuite);
  s["plugins"] = {"lib/libown.so"};
  write(d + "/suite.json", s.dump());
  std::string out;
  // Run from another directory: the path is the suite's, not the working directory's.
  EXPECT_EQ(run_shell("cd / && " + cli() + " validate " + d + "/suite.json", &out), 0) << out;
  s["plugins"] = {"own"};
  write(d + "/suite2.json", s.dump());
  EXPECT_EQ(run_shell("FEATBENCH_PLUGIN_PATH=/nonexistent:" + d + "/lib " + cli() + " validate " + d + "/suite2.json",
                      &out),
            0)
      << out;
  // The same plugin given twice (option and suite) is loaded once.
  EXPECT_EQ(run_shell(cli() + " validate " + d + "/suite.json --plugin " + d + "/lib/libown.so", &out), 0) << out;
}

// Every refusal: one line naming the file and the reason, exit 2, before any case runs.
TEST(Plugins, BadPluginsAreRefusedWithOneLineAndExit2) {
  const std::string d = tmpdir("bad");
  write(d + "/suite.json", kSuite);
  write(d + "/text.so", "this is not a shared library\n");
  struct Case {
    std::string plugin, expect;
  };
  const std::vector<Case> cases = {
      {d + "/missing.so", "no such file"},
      {"nosuchplugin", "not found"},
      {d + "/text.so", "cannot load plugin"},
      {FB_NOT_PLUGIN, "not a featbench plugin"},
      {FB_ABI_PLUGIN, "plugin built for featbench plugin ABI"},
      {FB_DUP_PLUGIN, "registers detector2d 'harris', which already exists (native)"},
  };
  for (const auto& c : cases) {
    std::string out;
    const int rc =
        run_shell(cli() + " run " + d + "/suite.json --quiet --out " + d + "/r.json --plugin " + c.plugin, &out);
    EXPECT_EQ(rc, 2) << c.plugin << ": " << out;
    EXPECT_NE(last_line(out).find(c.expect), std::string::npos) << c.plugin << ": " << out;
    EXPECT_EQ(out.find('\n'), out.size() - 1) << "more than one line: " << out;
    EXPECT_FALSE(fs::exists(d + "/r.json")) << c.plugin;
  }
  // Without the plugin, the suite's own detector is unknown: exit 2 too.
  std::string out;
  EXPECT_EQ(run_shell(cli() + " validate " + d + "/suite.json", &out), 2) << out;
  EXPECT_NE(out.find("shi-tomasi"), std::string::npos) << out;
}
