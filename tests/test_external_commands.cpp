// External commands (README: "External commands"): the command template split
// without a shell, the process runner (exit status, signals, timeouts that
// kill the whole process group, nothing left running), the one-line errors,
// the `command` components (detector2d, descriptor2d, detector3d,
// descriptor3d) with their inputs written and outputs read back and mapped,
// the timing and provenance fields of a report, featbench's own interruption,
// and the Python example (examples/python-detector/) against orb.opencv.
// No assertion is on speed: the time bounds below are 5x what the mechanism
// needs (a timeout of 1 s must end a call, not a machine's load).
#include <gtest/gtest.h>

#include <dirent.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "datasets/cloud3d.hpp"
#include "datasets/images2d.hpp"
#include "descriptors/descriptor2d.hpp"
#include "descriptors/descriptor3d.hpp"
#include "detectors/detector2d.hpp"
#include "detectors/detector3d.hpp"
#include "detectors/feature_io.hpp"
#include "harness/app/builtin.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "harness/core/command.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/process.hpp"
#include "reports/report_check.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

// Debian's interpreter, which has python3-opencv and python3-numpy (a
// python3 earlier on PATH, pyenv's say, may have neither).
const char* kPython = "/usr/bin/python3";

std::string temp_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/extcmd-" + name;
  fbtest::run_shell("rm -rf '" + d + "' && mkdir -p '" + d + "'");
  return d;
}

ExternalCommand::Spec spec(const std::string& command, double timeout_s = 60, const std::string& startup = "none") {
  ExternalCommand::Spec s;
  s.command = command;
  s.timeout_s = timeout_s;
  s.startup = startup;
  return s;
}

// The message of the std::exception f() throws ("" if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Whether process `pid` runs (exists and is not a zombie).
bool alive(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(in, line)) return false;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] != 'Z';
}

// Processes of process group `pgid` that run (not zombies).
std::vector<int> group_members(int pgid) {
  std::vector<int> out;
  DIR* d = ::opendir("/proc");
  if (!d) return out;
  while (dirent* e = ::readdir(d)) {
    const int pid = std::atoi(e->d_name);
    if (pid <= 0) continue;
    std::ifstream in(std::string("/proc/") + e->d_name + "/stat");
    std::string line;
    if (!std::getline(in, line)) continue;
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    std::string state;
    int ppid = 0, pgrp = 0;
    rest >> state >> ppid >> pgrp;
    if (pgrp == pgid && state != "Z") out.push_back(pid);
  }
  ::closedir(d);
  return out;
}

std::vector<int> read_pids(const std::string& path) {
  std::vector<int> v;
  std::ifstream in(path);
  int p;
  while (in >> p) v.push_back(p);
  return v;
}

// Waits up to 2 s for the processes to be gone (an orphan is reaped by init).
bool all_gone(const std::vector<int>& pids) {
  for (int i = 0; i < 200; ++i) {
    bool any = false;
    for (int p : pids) any |= alive(p);
    if (!any) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

const Registry& reg() { return builtin_registry(); }

template <class I>
std::unique_ptr<I> make(const std::string& kind, const json& params) {
  return reg().create<I>(reg().resolve(json{{"name", "command"}, {"params", params}}, kind, "$"));
}

cv::Mat test_image() { return fbtest::to_gray_for_test(synthetic_image(SyntheticKind::Shapes, {320, 240}, 7)); }

// ---- the template ----

TEST(CommandTemplate, SplitsLikeAShellWithoutOne) {
  const CommandTemplate t(R"(prog -a 'b c' "d \"e\"" f\ g {image} pre{out}post {{x}} '')", {"image", "out"}, "$.c");
  EXPECT_EQ(t.program(), "prog");
  const auto argv = t.expand({{"image", "/tmp/a b/it's.png"}, {"out", "/o"}});
  EXPECT_EQ(argv, (std::vector<std::string>{"prog", "-a", "b c", "d \"e\"", "f g", "/tmp/a b/it's.png", "pre/opost",
                                            "{x}", ""}));
  // Quoted for a terminal, it reads back the same (the report's example line).
  EXPECT_EQ(shell_join({"p", "a b", "it's", "x"}), R"(p 'a b' 'it'\''s' x)");
  EXPECT_TRUE(t.uses("out"));
  EXPECT_FALSE(CommandTemplate("prog {image}", {"image", "out"}, "$.c").uses("out"));
}

TEST(CommandTemplate, RefusesWhatOnlyAShellWouldMean) {
  const std::vector<std::string> ph = {"image", "out"};
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"det {image} | sort", "an unquoted '|': featbench runs the command without a shell"},
      {"det {image} > {out}", "an unquoted '>'"},
      {"det $HOME", "an unquoted '$'"},
      {"det \"$HOME\"", "'$' inside double quotes: featbench runs no shell"},
      {"det 'unclosed", "an unclosed '"},
      {"det {imgae}", "unknown placeholder {imgae} (this component has {image}, {out})"},
      {"det {", "a '{' that starts no placeholder (write {{ for a literal brace"},
      {"det }", "a lone '}'"},
      {"{image} x", "the program (the first word of \"{image} x\") cannot be a placeholder"},
      {"   ", "empty command"},
  };
  for (const auto& [text, want] : bad) {
    try {
      CommandTemplate(text, ph, "$.tasks[0].detectors[0].params.command");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("$.tasks[0].detectors[0].params.command: ", 0), 0u) << m;
      EXPECT_NE(m.find(want), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
}

// ---- the runner ----

TEST(Process, ExitStatusUsageAndWallTime) {
  const std::string d = temp_dir("process");
  ProcessOptions o;
  o.stderr_path = d + "/err.txt";
  // A child that burns some CPU: its time is the child's (wait4), not this thread's.
  const ProcessResult r = run_process({"/bin/sh", "-c", "i=0; while [ $i -lt 20000 ]; do i=$((i+1)); done; exit 3"}, o);
  EXPECT_EQ(r.end, ProcessResult::End::Exited);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(r.ok());
  EXPECT_GT(r.cpu_ms(), 0.0);
  EXPECT_GE(r.wall_ms, r.cpu_ms() * 0.5);  // one single-threaded child: CPU cannot exceed wall (margin for rounding)
  EXPECT_TRUE(run_process({"/bin/true"}, o).ok());
  EXPECT_THROW(run_process({d + "/no-such-program"}, o), std::runtime_error);
  EXPECT_EQ(find_program("sh").empty(), false);
  EXPECT_EQ(find_program("no-such-program-featbench"), "");
  EXPECT_TRUE(running_process_groups().empty());
}

TEST(ExternalCommand, NonZeroExitFailsWithTheStatusAndTheEndOfStderr) {
  const std::string d = temp_dir("exit");
  const ExternalCommand c("detector2d", spec("sh -c 'for i in 1 2 3 4 5; do echo \"line $i\" >&2; done; exit 3' sh"),
                          {"dir"}, {{"dir", "/x"}});
  EXPECT_EQ(error_of([&] {
              c.run({{"dir", d}}, d);
            }),
            "command sh exited with status 3; stderr: line 3 | line 4 | line 5");
  const ExternalCommand quiet("detector2d", spec("sh -c 'exit 1' sh"), {"dir"}, {{"dir", "/x"}});
  EXPECT_EQ(error_of([&] { quiet.run({{"dir", d}}, d); }), "command sh exited with status 1 (nothing on stderr)");
  // A signal, and stderr that is neither one line nor valid UTF-8: one line of valid UTF-8 in the record.
  const ExternalCommand seg("detector2d", spec("sh -c 'printf \"a\\tb\\377c\\n\" >&2; kill -SEGV $$' sh"), {"dir"},
                            {{"dir", "/x"}});
  const std::string m = error_of([&] { seg.run({{"dir", d}}, d); });
  EXPECT_EQ(m, "command sh was killed by signal 11 (SIGSEGV); stderr: a b?c");
  EXPECT_NO_THROW(json(m).dump());
}

TEST(ExternalCommand, ATimeoutKillsTheWholeProcessGroupAndLeavesNothingRunning) {
  const std::string d = temp_dir("timeout");
  // The shell starts a background sleep (a second member of its group), notes both pids, and waits.
  const ExternalCommand c("detector2d",
                          spec("sh -c 'sleep 30 & echo $! > \"$1\"; echo $$ >> \"$1\"; wait' sh {dir}/pids", 1.0),
                          {"dir"}, {{"dir", "/x"}});
  const auto t0 = std::chrono::steady_clock::now();
  const std::string m = error_of([&] { c.run({{"dir", d}}, d); });
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(m, "command sh timed out after 1 s (timeout_s); its process group was killed (nothing on stderr)");
  // 1 s, SIGTERM, and the 0.5 s grace at most: ~1.5 s; 10 s leaves room for a loaded machine.
  EXPECT_GE(s, 0.9);
  EXPECT_LT(s, 10.0);
  const std::vector<int> pids = read_pids(d + "/pids");
  ASSERT_EQ(pids.size(), 2u);
  EXPECT_TRUE(all_gone(pids)) << "sleep " << pids[0] << ", sh " << pids[1];
  EXPECT_TRUE(group_members(pids[1]).empty());
  EXPECT_TRUE(running_process_groups().empty());

  // A command that ignores SIGTERM gets SIGKILL after the grace.
  const ExternalCommand stubborn("detector2d",
                                 spec("sh -c 'trap \"\" TERM; echo $$ > \"$1\"; while :; do :; done' sh {dir}/pid",
                                      0.5),
                                 {"dir"}, {{"dir", "/x"}});
  EXPECT_NE(error_of([&] { stubborn.run({{"dir", d}}, d); }).find("timed out after 0.5 s"), std::string::npos);
  EXPECT_TRUE(all_gone(read_pids(d + "/pid")));
}

TEST(ExternalCommand, AFinishedCommandLeavesNoHelperBehind) {
  const std::string d = temp_dir("helper");
  const ExternalCommand c("detector2d", spec("sh -c 'sleep 30 & echo $! > \"$1\"' sh {dir}/pid"), {"dir"},
                          {{"dir", "/x"}});
  c.run({{"dir", d}}, d);  // exits 0 at once, leaving the sleep in its group
  EXPECT_TRUE(all_gone(read_pids(d + "/pid")));
}

TEST(ExternalCommand, AMissingProgramIsBadInputNamingTheField) {
  const std::string where = "$.tasks[0].detectors[0].params";
  EXPECT_EQ(error_of([&] {
              ExternalCommand::check(spec("no-such-program-fb {image} {out}"), {"image", "out"}, where);
            }),
            "$.tasks[0].detectors[0].params.command: program 'no-such-program-fb' not found on PATH");
  EXPECT_EQ(error_of([&] { ExternalCommand::check(spec("/nonexistent/det {image}"), {"image"}, where); }),
            "$.tasks[0].detectors[0].params.command: program '/nonexistent/det' not found (or not executable)");
  EXPECT_EQ(error_of([&] { ExternalCommand::check(spec("sh -c :", 60, "no-such-interp -c 1"), {"image"}, where); }),
            "$.tasks[0].detectors[0].params.startup_command: program 'no-such-interp' not found on PATH");
  // Through the CLI: exit 2 before any case runs, for validate and run alike.
  const std::string d = temp_dir("missing");
  std::ofstream(d + "/s.json") << R"({"name": "m", "tasks": [{"task": "repeatability2d",
    "detectors": [{"name": "command", "params": {"command": "no-such-program-fb {image} {out}"}}],
    "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 64, "height": 64}},
    "transforms": [{"name": "rotation", "levels": [10]}]}]})";
  for (const std::string args : {" validate " + d + "/s.json", " run " + d + "/s.json --out " + d + "/r.json"}) {
    std::string log;
    EXPECT_EQ(fbtest::run_shell(fbtest::cli() + args, &log), 2) << log;
    EXPECT_EQ(log,
              "featbench: error: " + d +
                  "/s.json: $.tasks[0].detectors[0].params.command: program 'no-such-program-fb' not found on PATH\n");
  }
  // And a component that needs its command set says so.
  std::ofstream(d + "/e.json") << R"({"name": "m", "tasks": [{"task": "repeatability2d", "detectors": ["command"],
    "dataset": {"name": "synthetic2d", "params": {"count": 1}}, "transforms": [{"name": "rotation", "levels": [10]}]}]})";
  std::string log;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " validate " + d + "/e.json", &log), 2);
  EXPECT_NE(log.find("$.tasks[0].detectors[0].params.command: empty command"), std::string::npos) << log;
}

TEST(ExternalCommand, StartUpCostIsMeasuredAndPositive) {
  const ExternalCommand c("detector2d", spec("sh -c : {dir}", 60, "auto"), {"dir"}, {{"dir", "/x"}});
  const ProcessStart& s = c.start();
  EXPECT_GT(s.empty_ms, 0.0);
  EXPECT_EQ(s.empty_runs, 5);
  EXPECT_NE(s.empty_command.find("true"), std::string::npos);
  EXPECT_GT(s.noop_ms, 0.0);  // sh -c :
  EXPECT_NE(s.noop_command.find("sh -c :"), std::string::npos) << s.noop_command;
  EXPECT_EQ(noop_command_for("/usr/bin/python3.11"), (std::vector<std::string>{"/usr/bin/python3.11", "-c", "pass"}));
  EXPECT_TRUE(noop_command_for("/usr/local/bin/mydet").empty());
  const ExternalCommand none("detector2d", spec("sh -c : {dir}", 60, "none"), {"dir"}, {{"dir", "/x"}});
  EXPECT_LT(none.start().noop_ms, 0.0);
}

// ---- the components ----

// A file in `format` holding these keypoints, for a command to copy to {out}.
std::string prepared_features(const std::string& dir, const std::string& name, const Features2D& f,
                              FeatureFormat format) {
  const std::string p = dir + "/" + name;
  write_features2d(p, f, format);
  return p;
}

std::vector<cv::KeyPoint> some_keypoints() {
  std::vector<cv::KeyPoint> k;
  for (int i = 0; i < 12; ++i)
    k.emplace_back(cv::Point2f(20.25f + 17 * i, 30.5f + 11 * (i % 5)), 7.f + i, i % 2 ? 30.f * i : -1.f, 100.f - i, 0,
                   -1);
  return k;
}

TEST(CommandDetector, ReadsWhatTheCommandWrote) {
  const std::string d = temp_dir("det2d");
  Features2D f;
  f.regions.keypoints = some_keypoints();
  const std::string file = prepared_features(d, "kps.npz", f, FeatureFormat::Npz);
  const auto det = make<Detector2D>("detector2d", {{"command", "cp " + file + " {out}"}});
  const auto kps = det->detect(test_image());
  ASSERT_EQ(kps.size(), f.regions.keypoints.size());
  // detect() puts them in canonical order (response descending): the order written.
  for (size_t i = 0; i < kps.size(); ++i) {
    EXPECT_EQ(kps[i].pt, f.regions.keypoints[i].pt) << i;
    EXPECT_EQ(kps[i].size, f.regions.keypoints[i].size) << i;
  }
}

TEST(CommandDetector, PathsWithBlanksStayOneArgument) {
  const std::string d = temp_dir("blanks");
  const std::string tmp = d + "/a dir with 'blanks'";
  ASSERT_EQ(fbtest::run_shell("mkdir -p \"" + tmp + "\""), 0);
  Features2D f;
  f.regions.keypoints = some_keypoints();
  const std::string file = prepared_features(d, "kps.npz", f, FeatureFormat::Npz);
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  ::setenv("TMPDIR", tmp.c_str(), 1);
  // Exactly three arguments, the image a file: no word was split.
  const auto det =
      make<Detector2D>("detector2d",
                       {{"command",
                         "sh -c '[ $# = 3 ] && [ -f \"$1\" ] && cp \"$3\" \"$2\"' sh {image} {out} " + file}});
  const std::string err = error_of([&] { det->detect(test_image()); });
  if (old) ::setenv("TMPDIR", saved.c_str(), 1);
  else ::unsetenv("TMPDIR");
  EXPECT_EQ(err, "");
  // The call's folder is removed.
  std::string listing;
  fbtest::run_shell("ls -A \"" + tmp + "\"", &listing);
  EXPECT_EQ(listing, "");
}

TEST(CommandDetector, BadOutputFailsWithTheReadersOneLineError) {
  const cv::Mat img = test_image();
  const auto garbage =
      make<Detector2D>("detector2d", {{"command", "sh -c 'echo garbage > \"$1\"' sh {out}"}, {"format", "aff"}});
  const std::string m = error_of([&] { garbage->detect(img); });
  EXPECT_EQ(m.rfind("command sh wrote a bad output file: ", 0), 0u) << m;
  EXPECT_NE(m.find("out.aff"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  const auto nothing = make<Detector2D>("detector2d", {{"command", "sh -c 'echo working >&2' sh {out}"}});
  EXPECT_EQ(error_of([&] { nothing->detect(img); }),
            "command sh exited with status 0 but wrote no out.npz; stderr: working");
}

TEST(CommandDescriptor, MapsTheWrittenKeypointsBackToTheHandedOnes) {
  const std::string d = temp_dir("desc2d");
  // The command reads the keypoints featbench wrote, leaves out every third,
  // writes the rest in reverse order, 1e-4 px off, with rows (x, y, i).
  std::ofstream(d + "/desc.py") << R"(import sys
import numpy as np
k = np.load(sys.argv[1])["keypoints"]
keep = [i for i in range(len(k)) if i % 3 != 0][::-1]
out = k[keep].copy()
out[:, :2] += 1e-4
rows = np.array([[k[i, 0], k[i, 1], i] for i in keep], dtype=np.float32)
mode = sys.argv[3]
if mode == "stranger": out[0, 0] += 5
if mode == "twice": out[1] = out[0]
with open(sys.argv[2], "wb") as f:
    np.savez(f, keypoints=out, descriptors=rows)
)";
  const std::vector<cv::KeyPoint> handed = some_keypoints();
  auto desc = [&](const std::string& mode) {
    return make<Descriptor2D>("descriptor2d",
                              {{"command", std::string(kPython) + " " + d + "/desc.py {keypoints} {out} " + mode}});
  };
  const Described r = desc("ok")->compute(test_image(), handed);
  std::vector<int> keep;
  for (int i = static_cast<int>(handed.size()) - 1; i >= 0; --i)
    if (i % 3 != 0) keep.push_back(i);
  ASSERT_EQ(r.keypoints.size(), keep.size());
  ASSERT_EQ(r.descriptors.rows, static_cast<int>(keep.size()));
  EXPECT_EQ(r.rejected_border, static_cast<int>(handed.size() - keep.size()));
  for (size_t j = 0; j < keep.size(); ++j) {
    const cv::KeyPoint& h = handed[keep[j]];
    // The handed keypoint itself, every field as the detector gave it.
    EXPECT_EQ(r.keypoints[j].pt, h.pt) << j;
    EXPECT_EQ(r.keypoints[j].size, h.size) << j;
    EXPECT_EQ(r.keypoints[j].angle, h.angle) << j;
    EXPECT_EQ(r.keypoints[j].response, h.response) << j;
    EXPECT_EQ(r.descriptors.at<float>(static_cast<int>(j), 2), static_cast<float>(keep[j])) << j;
  }
  EXPECT_NE(error_of([&] {
              desc("stranger")->compute(test_image(), handed);
            }).find("is not one of the 12 keypoints it was handed (within match_tolerance_px 0.01)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { desc("twice")->compute(test_image(), handed); }).find("was written twice"),
            std::string::npos);
}

TEST(CommandDescriptor, PythonOrbGivesOrbOpencvsDescriptors) {
  const cv::Mat img = test_image();
  const auto det = reg().create<Detector2D>(reg().resolve("orb.opencv", "detector2d", "$"));
  const std::vector<cv::KeyPoint> kps = det->detect(img);
  ASSERT_GT(kps.size(), 50u);
  const auto ref = reg().create<Descriptor2D>(reg().resolve("orb.opencv", "descriptor2d", "$"));
  const auto py =
      make<Descriptor2D>("descriptor2d",
                         {{"command", std::string(kPython) + " " FB_SOURCE_DIR "/examples/python-detector/describe.py "
                                                             "{image} {keypoints} {out}"},
                          {"distance", "hamming"}});
  const Described a = ref->compute(img, kps), b = py->compute(img, kps);
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  EXPECT_EQ(a.rejected_border, b.rejected_border);
  // OpenCV returns the keypoints grouped by pyramid level (and moved by 1e-5 px
  // by its rescaling): pair them by position.
  int same = 0;
  for (size_t i = 0; i < b.keypoints.size(); ++i)
    for (size_t j = 0; j < a.keypoints.size(); ++j)
      if (cv::norm(a.keypoints[j].pt - b.keypoints[i].pt) < 1e-3 && a.keypoints[j].size == b.keypoints[i].size) {
        same += cv::norm(a.descriptors.row(static_cast<int>(j)), b.descriptors.row(static_cast<int>(i)),
                         cv::NORM_HAMMING) == 0;
        break;
      }
  EXPECT_EQ(same, static_cast<int>(b.keypoints.size()));
}

Cloud small_cloud() {
  Cloud c = synthetic_shape(Shape3D::Sphere, 400, 3);
  return c;
}

TEST(Command3D, PlyRoundTripsBitIdentically) {
  const std::string d = temp_dir("ply");
  Cloud c = small_cloud();
  c.normals[3] = Eigen::Vector3f(NAN, NAN, NAN);
  write_ply(d + "/c.ply", c);
  size_t dropped = 0;
  const Cloud back = load_cloud_file(d + "/c.ply", &dropped);
  ASSERT_EQ(back.size(), c.size());
  EXPECT_EQ(dropped, 0u);
  ASSERT_TRUE(back.has_normals());
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(back.points[i], c.points[i]) << i;
    if (i != 3) EXPECT_EQ(back.normals[i], c.normals[i]) << i;
  }
  EXPECT_TRUE(std::isnan(back.normals[3].x()));
}

TEST(Command3D, DescriptorRowsByIndexAndDetectorPointsSnapped) {
  const std::string d = temp_dir("cmd3d");
  const Cloud c = small_cloud();
  const double mr = mesh_resolution(c);
  // Detector: points near cloud points 5, 17, 40 snap to them; one far away fails.
  Features3D pts;
  for (int i : {40, 5, 17}) pts.points.push_back(c.points[i] + Eigen::Vector3f(0.1f * mr, 0, 0));
  write_features3d(d + "/pts.txt", pts, FeatureFormat::Text);
  const auto det = make<Keypoint3D>("detector3d", {{"command", "cp " + d + "/pts.txt {out}"}});
  EXPECT_EQ(det->detect(c, mr), (std::vector<int>{5, 17, 40}));
  pts.points.push_back(c.points[0] + Eigen::Vector3f(30.f * mr, 0, 0));
  write_features3d(d + "/far.txt", pts, FeatureFormat::Text);
  const auto far = make<Keypoint3D>("detector3d", {{"command", "cp " + d + "/far.txt {out}"}});
  EXPECT_NE(error_of([&] { far->detect(c, mr); }).find("mesh resolutions from the nearest cloud point"),
            std::string::npos);

  // Descriptor: rows given with indices, out of order; keypoint 17 gets none: an invalid descriptor.
  const std::vector<int> kps = {5, 17, 40, 99};
  Features3D rows;
  rows.indices = {99, 40, 5};
  rows.descriptors = (cv::Mat_<float>(3, 2) << 99, 1, 40, 0, 5, 1);
  write_features3d(d + "/rows.txt", rows, FeatureFormat::Text);
  const auto desc = make<Descriptor3D>("descriptor3d", {{"command", "cp " + d + "/rows.txt {out}"}});
  const Described3D r = desc->compute(c, kps, mr);
  ASSERT_EQ(r.descriptors.rows, 4);
  EXPECT_EQ(r.valid, (std::vector<char>{1, 0, 1, 1}));
  EXPECT_EQ(r.descriptors.at<float>(0, 0), 5.f);
  EXPECT_EQ(r.descriptors.at<float>(2, 0), 40.f);
  EXPECT_EQ(r.descriptors.at<float>(3, 0), 99.f);
  // The command saw the cloud and the keypoint indices featbench wrote.
  const auto echo = make<
      Descriptor3D>("descriptor3d",
                    {{"command",
                      "sh -c 'cp \"$1\" \"$3\"/cloud-seen.ply; cp \"$2\" \"$3\"/kps-seen.txt; cp \"$4\" \"$5\"' sh "
                      "{cloud} {keypoints} " +
                          d + " " + d + "/rows.txt {out}"}});
  echo->compute(c, kps, mr);
  EXPECT_EQ(load_cloud_file(d + "/cloud-seen.ply", nullptr).size(), c.size());
  EXPECT_EQ(read_features3d(d + "/kps-seen.txt", FeatureFormat::Text).indices, kps);
}

// ---- reports ----

TEST(CommandReport, TimingAndProvenanceSayWhatTheProcessesCost) {
  const std::string d = temp_dir("report");
  Features2D f;
  f.regions.keypoints = some_keypoints();
  const std::string file = prepared_features(d, "kps.npz", f, FeatureFormat::Npz);
  const std::string text = R"({"name": "c", "repetitions": 3, "tasks": [{"task": "repeatability2d",
    "detectors": [{"name": "command", "params": {"command": "sh -c 'cp \"$1\" \"$2\"' sh )" +
                           file + R"( {out}"}}],
    "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 320, "height": 240}},
    "transforms": [{"name": "rotation", "levels": [10]}]}]})";
  Suite s = parse_suite(text, "c.json", reg());
  RunSettings rs;
  rs.repetitions = 3;
  rs.threads = 2;
  const RunOutcome o = run_suite(s, rs, false);
  EXPECT_NO_THROW(validate_report(o.report, "c.json"));
  ASSERT_EQ(o.report["records"].size(), 1u);
  const json& rec = o.report["records"][0];
  ASSERT_EQ(rec["status"], "ok") << rec.dump();
  for (const char* key : {"detect_a", "detect_b"}) {
    const json& t = rec["timing"][key];
    EXPECT_EQ(t["child_cpu_ms"]["samples"].size(), 3u) << key;
    EXPECT_EQ(t["child_wall_ms"]["samples"].size(), 3u) << key;
    EXPECT_EQ(t["processes_per_call"], 1.0) << key;
    EXPECT_GT(t["process_start"]["empty"]["median_ms"].get<double>(), 0.0) << key;
    EXPECT_GT(t["process_start"]["noop"]["median_ms"].get<double>(), 0.0) << key;  // sh -c :
    // The call's wall time holds the process's.
    EXPECT_GE(t["wall_ms"]["median"].get<double>(), t["child_wall_ms"]["min"].get<double>()) << key;
  }
  EXPECT_FALSE(rec["timing"]["evaluate"].contains("child_cpu_ms"));
  const json& ext = o.report["provenance"]["external_commands"];
  ASSERT_EQ(ext.size(), 1u) << ext.dump();
  EXPECT_EQ(ext[0]["kind"], "detector2d");
  EXPECT_EQ(ext[0]["command"], "sh -c 'cp \"$1\" \"$2\"' sh " + file + " {out}");
  EXPECT_NE(ext[0]["program"].get<std::string>().find("/sh"), std::string::npos);
  EXPECT_NE(ext[0]["example"].get<std::string>().find("featbench-cmd-XXXXXX/out.npz"), std::string::npos)
      << ext[0]["example"];
  // A suite without commands lists none.
  Suite plain = parse_suite(R"({"name": "p", "tasks": [{"task": "repeatability2d", "detectors": ["harris"],
    "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 96, "height": 96}},
    "transforms": [{"name": "rotation", "levels": [10]}]}]})",
                            "p.json", reg());
  EXPECT_EQ(run_suite(plain, rs, false).report["provenance"]["external_commands"], json::array());
}

// ---- featbench's interruption ----

TEST(CommandSignals, SigintStopsARunningCommandAndLeavesNoProcess) {
  const std::string d = temp_dir("sigint");
  std::ofstream(d + "/s.json") << R"({"name": "s", "repetitions": 1, "tasks": [{"task": "repeatability2d",
    "detectors": [{"name": "command", "params": {"command": "sh -c 'echo $$ >> \"$1\"; exec sleep 30' sh )" +
                                      d +
                                      R"(/pids", "startup_command": "none"}}],
    "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 96, "height": 96}},
    "transforms": [{"name": "rotation", "levels": [10]}]}]})";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string log = d + "/log.txt";
    if (!std::freopen(log.c_str(), "w", stderr)) ::_exit(126);
    const std::string exe = fbtest::cli(), suite = d + "/s.json", out = d + "/r.json";
    ::execl(exe.c_str(), exe.c_str(), "run", suite.c_str(), "--out", out.c_str(), "--threads", "2",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Once the commands run (each writes its pid), interrupt featbench.
  for (int i = 0; i < 600 && read_pids(d + "/pids").empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::vector<int> first = read_pids(d + "/pids");
  ASSERT_FALSE(first.empty()) << fbtest::slurp(d + "/log.txt");
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(pid, SIGINT);
  int st = 0;
  ::waitpid(pid, &st, 0);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 130) << st << " " << fbtest::slurp(d + "/log.txt");
  EXPECT_LT(s, 10.0);  // documented: 2 s
  EXPECT_TRUE(all_gone(read_pids(d + "/pids")));
  EXPECT_NE(::access((d + "/r.json").c_str(), F_OK), 0);
}

// ---- the Python example ----

// examples/python-detector/detect.py runs cv2.ORB_create with orb.opencv's
// parameters, so every case of its suite must score exactly as orb.opencv:
// the same keypoints, to the bit, give the same repeatability.
TEST(PythonDetectorExample, ScoresExactlyAsOrbOpencv) {
  const std::string d = temp_dir("example");
  const std::string out = d + "/r.json";
  std::string log;
  ASSERT_EQ(fbtest::run_shell("cd " FB_SOURCE_DIR " && " + fbtest::cli() +
                                  " run examples/python-detector/suite.json --quiet --threads 2 --out " + out,
                              &log),
            0)
      << log;
  const json r = json::parse(fbtest::slurp(out));
  std::map<std::string, json> orb, py;
  for (const auto& rec : r["records"]) {
    ASSERT_EQ(rec["status"], "ok") << rec.dump();
    const std::string key = rec["label"].get<std::string>() + "/" + rec["dataset"]["item"].get<std::string>() + "/" +
                            rec["transform"]["name"].get<std::string>() + "@" + rec["transform"]["level"].dump();
    (rec["components"]["detector"]["name"] == "orb.opencv" ? orb : py)[key] = rec["metrics"];
  }
  ASSERT_EQ(orb.size(), py.size());
  ASSERT_EQ(orb.size(), 2u);  // the synthetic rotation and graf1 -> graf3
  for (const auto& [key, m] : orb) {
    ASSERT_TRUE(py.count(key)) << key;
    EXPECT_EQ(py[key], m) << key;
    // Sane values, not merely equal ones: hundreds of keypoints, a repeatability above 0.2.
    EXPECT_GT(m["n_a"].get<double>(), 100) << key;
    EXPECT_GT(m["repeatability"].get<double>(), 0.2) << key;
  }
  // The report shows what Python's start-up costs beside the command's wall time.
  bool saw = false;
  for (const auto& rec : r["records"])
    if (rec["components"]["detector"]["name"] == "command") {
      const json& t = rec["timing"]["detect_a"];
      EXPECT_GT(t["process_start"]["noop"]["median_ms"].get<double>(), 0.0);
      EXPECT_GT(t["child_cpu_ms"]["median"].get<double>(), 0.0);
      saw = true;
    }
  EXPECT_TRUE(saw);
}

}  // namespace
