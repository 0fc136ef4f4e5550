// Nothing lost, nothing half-done: the report at --out is either the previous
// one or a complete new one, whatever happens to the process (kill -9 at any
// moment, SIGINT, SIGTERM); a bad --out is refused before any case runs; what
// is at --out and is not a regular file is never replaced.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <random>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "reports/report.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

std::string temp_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/out-safety-" + name;
  fbtest::run_shell("rm -rf '" + d + "' && mkdir -p '" + d + "'");
  return d;
}

using fbtest::slurp;

// A suite of a few seconds (many small cases), so signals land mid-run.
const char* kSlowSuite = R"({"name": "slow", "repetitions": 2, "tasks": [{"task": "repeatability2d",
  "detectors": ["harris", "sift.opencv", "orb.opencv", "akaze.opencv", "brisk.opencv", "harris-laplace"],
  "dataset": {"name": "synthetic2d", "params": {"count": 4, "width": 640, "height": 480}},
  "transforms": [{"name": "rotation", "levels": [5, 10, 15, 20, 25, 30, 35, 40]},
                 {"name": "viewpoint", "levels": [10, 20, 30, 40, 50]}]}]})";
const char* kQuickSuite = R"({"name": "quick", "repetitions": 1, "tasks": [{"task": "repeatability2d",
  "detectors": ["harris"], "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 160, "height": 120}},
  "transforms": [{"name": "rotation", "levels": [10]}]}]})";

// About half a second: long enough that the seeded kill times below land mid-run.
const char* kKillSuite = R"({"name": "kill", "repetitions": 1, "tasks": [{"task": "repeatability2d",
  "detectors": ["harris", "sift.opencv"], "dataset": {"name": "synthetic2d", "params": {"count": 2, "width": 320, "height": 240}},
  "transforms": [{"name": "rotation", "levels": [10, 20, 30]}]}]})";

std::string write_suite(const std::string& dir, const char* text) {
  const std::string p = dir + "/suite.json";
  std::ofstream(p) << text;
  return p;
}

// Starts the CLI with these arguments; returns its pid (stdout/stderr to `log`).
pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    FILE* f = std::freopen(log.c_str(), "w", stdout);
    (void)f;
    ::dup2(1, 2);
    std::vector<char*> argv;
    const std::string exe = fbtest::cli();
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// Waits for the child; returns its exit code, or 1000 + signal if a signal killed it.
int wait_exit(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 1000 + WTERMSIG(st);
}

// Whether process `pid` catches signal `sig` (its SigCgt mask in /proc).
bool catches(pid_t pid, int sig) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("SigCgt:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> (sig - 1)) & 1;
  return false;
}

bool is_complete_report(const std::string& path) {
  try {
    const json j = json::parse(slurp(path));
    return j.contains("summary") && j.contains("records") && j.contains("provenance");
  } catch (const std::exception&) {
    return false;
  }
}

TEST(OutputSafety, BadOutIsRefusedBeforeAnyCaseRuns) {
  const std::string d = temp_dir("bad-out");
  const std::string suite = write_suite(d, kSlowSuite);
  std::string log;
  // A missing folder: exit 4 at once (the slow suite would take seconds to run first).
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " run " + suite + " --quiet --out " + d + "/nope/r.json", &log), 4);
  EXPECT_NE(log.find("folder " + d + "/nope does not exist"), std::string::npos) << log;
  // A FIFO (as a device node would be) and a folder are not replaced.
  ASSERT_EQ(::mkfifo((d + "/fifo").c_str(), 0644), 0);
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " run " + suite + " --quiet --out " + d + "/fifo", &log), 4);
  EXPECT_NE(log.find("not a regular file"), std::string::npos) << log;
  struct stat st {};
  ASSERT_EQ(::lstat((d + "/fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  ::mkdir((d + "/dir").c_str(), 0755);
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " run " + suite + " --quiet --out " + d + "/dir", &log), 4);
  // A symbolic link is refused and left pointing where it pointed.
  std::ofstream(d + "/target.json") << "keep";
  ASSERT_EQ(::symlink((d + "/target.json").c_str(), (d + "/link.json").c_str()), 0);
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " run " + suite + " --quiet --out " + d + "/link.json", &log), 4);
  EXPECT_NE(log.find("symbolic link"), std::string::npos) << log;
  EXPECT_EQ(slurp(d + "/target.json"), "keep");
  ASSERT_EQ(::lstat((d + "/link.json").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  // The same checks guard every writer.
  EXPECT_THROW(write_text_atomic(d + "/fifo", "x"), std::runtime_error);
}

TEST(OutputSafety, KeepsTheModeAndTakesLongNames) {
  const std::string d = temp_dir("mode");
  const std::string suite = write_suite(d, kQuickSuite);
  const std::string out = d + "/r.json";
  std::ofstream(out) << "old";
  ASSERT_EQ(::chmod(out.c_str(), 0600), 0);
  std::string log;
  ASSERT_EQ(fbtest::run_shell(fbtest::cli() + " run " + suite + " --quiet --out " + out, &log), 0) << log;
  struct stat st {};
  ASSERT_EQ(::stat(out.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_TRUE(is_complete_report(out));
  // 250 characters: valid on every Linux file system (NAME_MAX 255), so valid here.
  const std::string long_name = d + "/" + std::string(245, 'r') + ".json";
  ASSERT_EQ(fbtest::run_shell(fbtest::cli() + " run " + suite + " --quiet --out " + long_name, &log), 0) << log;
  EXPECT_TRUE(is_complete_report(long_name));
}

TEST(OutputSafety, StaleTemporariesOfAKilledRunAreRemoved) {
  const std::string d = temp_dir("stale");
  const std::string out = d + "/r.txt";
  // A pid that cannot be running: above the kernel's pid_max (at most 2^22).
  const std::string stale = atomic_temp_path(out, 99999999);
  std::ofstream(stale) << "partial";
  // Another output's temporary and a running process's (ours) are left alone.
  const std::string other = atomic_temp_path(d + "/other.txt", 99999999);
  std::ofstream(other) << "partial";
  const std::string live = atomic_temp_path(out, ::getpid() == 1 ? 2 : 1);  // pid 1 always runs
  std::ofstream(live) << "partial";
  write_text_atomic(out, "new\n");
  EXPECT_EQ(slurp(out), "new\n");
  EXPECT_NE(::access(stale.c_str(), F_OK), 0) << "stale temporary left: " << stale;
  EXPECT_EQ(::access(other.c_str(), F_OK), 0);
  EXPECT_EQ(::access(live.c_str(), F_OK), 0);
  // The temporaries are hidden and say what they are.
  EXPECT_NE(stale.find("/."), std::string::npos);
  EXPECT_NE(stale.find(".featbench-tmp."), std::string::npos);
}

TEST(OutputSafety, KillNineNeverLeavesAPartialOrDamagedReport) {
  const std::string d = temp_dir("kill9");
  const std::string suite = write_suite(d, kKillSuite);
  const std::string out = d + "/r.json";
  std::string log;
  ASSERT_EQ(fbtest::run_shell(fbtest::cli() + " run " + suite + " --quiet --out " + out, &log), 0) << log;
  std::mt19937 rng(12345);                              // seeded: the same kill times each run
  std::uniform_int_distribution<int> delay_ms(0, 400);  // the run takes about 0.5 s
  int killed = 0;
  for (int k = 0; k < 16; ++k) {
    const std::string before = slurp(out);
    const pid_t pid = spawn({"run", suite, "--quiet", "--out", out}, d + "/log.txt");
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    ::kill(pid, SIGKILL);
    killed += wait_exit(pid) == 1000 + SIGKILL;
    // Either untouched or a complete new report: never partial.
    const std::string after = slurp(out);
    EXPECT_TRUE(after == before || is_complete_report(out)) << "try " << k << ": " << after.size() << " bytes";
    EXPECT_TRUE(is_complete_report(out)) << "try " << k;
  }
  EXPECT_GE(killed, 8);  // most tries land mid-run
  // The next complete run removes the temporaries the killed ones left.
  ASSERT_EQ(fbtest::run_shell(fbtest::cli() + " run " + suite + " --quiet --out " + out, &log), 0) << log;
  std::string listing;
  fbtest::run_shell("ls -a '" + d + "'", &listing);
  EXPECT_EQ(listing.find("featbench-tmp"), std::string::npos) << listing;
}

class Signals : public ::testing::TestWithParam<int> {};

TEST_P(Signals, StopTheRunQuicklyAndWriteNothing) {
  const int sig = GetParam();
  const std::string d = temp_dir("signal-" + std::to_string(sig));
  const std::string suite = write_suite(d, kSlowSuite);
  const std::string out = d + "/r.json";
  std::ofstream(out) << "previous";
  const pid_t pid = spawn({"run", suite, "--out", out, "--threads", "2"}, d + "/log.txt");
  // Once the run has installed its handlers (a sanitizer build starts slowly), and into the cases.
  for (int i = 0; i < 400 && !catches(pid, sig); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(catches(pid, sig)) << slurp(d + "/log.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(pid, sig);
  const int rc = wait_exit(pid);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc, 128 + sig) << "exit code (1000 + n: killed by signal n) " << slurp(d + "/log.txt");
  // The documented bound is 2 s after the signal; 10 s leaves room for a loaded machine
  // (the suite itself runs for much longer than that).
  EXPECT_LT(s, 10.0);
  EXPECT_EQ(slurp(out), "previous");
  EXPECT_NE(slurp(d + "/log.txt").find(sig == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"),
            std::string::npos)
      << slurp(d + "/log.txt");
}

INSTANTIATE_TEST_SUITE_P(IntAndTerm, Signals, ::testing::Values(SIGINT, SIGTERM));

}  // namespace
