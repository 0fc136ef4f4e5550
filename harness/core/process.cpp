// Child processes (declared in harness/core/process.hpp): posix_spawn into a
// process group of its own, a pidfd to wait with a timeout, wait4 for the
// usage, the group killed on timeout, cancellation and exit.
#include "harness/core/process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace fb {

namespace {

std::atomic<bool> g_cancelled{false};

// The process groups of running children, for kill_processes_now(): a fixed
// table of atomics, since a signal handler may read it (no lock, no
// allocation). 0: a free slot. A table full of children (more than kSlots
// running at once) leaves the next ones out of it; run_process still kills
// them itself on cancellation.
constexpr int kSlots = 4096;
std::atomic<pid_t> g_groups[kSlots];

int track(pid_t pgid) {
  for (int i = 0; i < kSlots; ++i) {
    pid_t expected = 0;
    if (g_groups[i].compare_exchange_strong(expected, pgid)) return i;
  }
  return -1;
}
void untrack(int slot) {
  if (slot >= 0) g_groups[slot].store(0);
}

double ms_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Waits up to `timeout_ms` for the child to exit without reaping it (so that
// its process group id cannot be reused while we still signal the group).
class ExitWaiter {
 public:
  explicit ExitWaiter(pid_t pid) : pid_(pid) {
#ifdef SYS_pidfd_open
    fd_ = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
#endif
  }
  ~ExitWaiter() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool wait(int timeout_ms) {
    if (fd_ >= 0) {
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, timeout_ms);
      if (r > 0) return true;
      if (r == 0 || errno == EINTR) return false;
      ::close(fd_);  // an unusable pidfd: poll the child's state instead
      fd_ = -1;
    }
    // Without a pidfd (a kernel before 5.3): look, then sleep a little,
    // starting short so that a quick child's wall time stays accurate.
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      siginfo_t si{};
      if (::waitid(P_PID, static_cast<id_t>(pid_), &si, WEXITED | WNOHANG | WNOWAIT) == 0 && si.si_pid == pid_)
        return true;
      const double spent = ms_between(t0, std::chrono::steady_clock::now());
      if (spent >= timeout_ms) return false;
      std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(std::min(5000.0, 100 + spent * 100))));
    }
  }

 private:
  pid_t pid_;
  int fd_ = -1;
};

// posix_spawn's attributes and file actions, released however we leave.
struct SpawnSetup {
  posix_spawnattr_t attr;
  posix_spawn_file_actions_t fa;
  SpawnSetup() {
    posix_spawnattr_init(&attr);
    posix_spawn_file_actions_init(&fa);
  }
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
  }
};

}  // namespace

void cancel_processes() { g_cancelled.store(true); }
bool processes_cancelled() { return g_cancelled.load(); }

void kill_processes_now() {
  for (int i = 0; i < kSlots; ++i)
    if (const pid_t g = g_groups[i].load(); g > 0) ::kill(-g, SIGKILL);
}

std::vector<int> running_process_groups() {
  std::vector<int> out;
  for (int i = 0; i < kSlots; ++i)
    if (const pid_t g = g_groups[i].load(); g > 0) out.push_back(g);
  return out;
}

ChildCosts& this_thread_child_costs() {
  thread_local ChildCosts c;
  return c;
}

ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& opt) {
  if (argv.empty() || argv[0].empty()) throw std::runtime_error("run_process: no program");
  ProcessResult res;
  if (processes_cancelled()) {
    res.end = ProcessResult::End::Cancelled;
    return res;
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  SpawnSetup s;
  sigset_t all, none;
  sigfillset(&all);
  sigdelset(&all, SIGKILL);
  sigdelset(&all, SIGSTOP);
  sigemptyset(&none);
  posix_spawnattr_setflags(&s.attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  posix_spawnattr_setpgroup(&s.attr, 0);  // a group of its own, led by the child
  posix_spawnattr_setsigdefault(&s.attr, &all);
  posix_spawnattr_setsigmask(&s.attr, &none);
  const std::string out = opt.stdout_path.empty() ? "/dev/null" : opt.stdout_path;
  const std::string err = opt.stderr_path.empty() ? "/dev/null" : opt.stderr_path;
  posix_spawn_file_actions_addopen(&s.fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&s.fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&s.fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 34))
  // Other threads open files without O_CLOEXEC (OpenCV's image I/O, say): none reaches the child.
  posix_spawn_file_actions_addclosefrom_np(&s.fa, 3);
#endif
  if (!opt.cwd.empty()) posix_spawn_file_actions_addchdir_np(&s.fa, opt.cwd.c_str());

  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, args[0], &s.fa, &s.attr, args.data(), environ);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  const int slot = track(pid);

  using End = ProcessResult::End;
  End reason = End::Exited;
  ExitWaiter waiter(pid);
  const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(opt.timeout_s > 0 ? opt.timeout_s : 0));
  std::chrono::steady_clock::time_point kill_at{};
  bool term_sent = false, kill_sent = false;
  auto now = t0;
  for (;;) {
    // Slices of at most 20 ms, so that a cancellation is seen at once.
    int slice = 20;
    if (!term_sent && opt.timeout_s > 0) slice = static_cast<int>(std::clamp(ms_between(now, deadline) + 1, 0.0, 20.0));
    else if (term_sent && !kill_sent) slice = static_cast<int>(std::clamp(ms_between(now, kill_at) + 1, 0.0, 20.0));
    const bool exited = waiter.wait(slice);
    now = std::chrono::steady_clock::now();
    if (exited) break;
    if (!term_sent) {
      if (processes_cancelled()) reason = End::Cancelled;
      else if (opt.timeout_s > 0 && now >= deadline) reason = End::TimedOut;
      if (reason != End::Exited) {
        ::kill(-pid, SIGTERM);
        ::kill(pid, SIGTERM);  // in case it left its group
        term_sent = true;
        kill_at = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(std::max(0.0, opt.kill_grace_s)));
      }
    } else if (!kill_sent && now >= kill_at) {
      ::kill(-pid, SIGKILL);
      ::kill(pid, SIGKILL);
      kill_sent = true;
    }
  }
  res.wall_ms = ms_between(t0, now);
  // The child has exited but is not reaped yet, so its group id is still
  // its own: whatever it left running in the group goes now.
  ::kill(-pid, SIGKILL);
  int status = 0;
  rusage ru{};
  while (::wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {
  }
  untrack(slot);
  res.user_ms = ru.ru_utime.tv_sec * 1e3 + ru.ru_utime.tv_usec / 1e3;
  res.sys_ms = ru.ru_stime.tv_sec * 1e3 + ru.ru_stime.tv_usec / 1e3;
  res.end = reason;
  if (WIFEXITED(status)) res.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) res.signal = WTERMSIG(status);
  if (reason == End::Exited && WIFSIGNALED(status)) res.end = End::Signalled;
  ChildCosts& c = this_thread_child_costs();
  c.cpu_ms += res.cpu_ms();
  c.wall_ms += res.wall_ms;
  ++c.processes;
  return res;
}

std::string find_program(const std::string& program) {
  auto executable = [](const std::string& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
  };
  if (program.empty()) return "";
  if (program.find('/') != std::string::npos) return executable(program) ? program : "";
  const char* env = std::getenv("PATH");
  const std::string path = env ? env : "/usr/local/bin:/usr/bin:/bin";
  size_t start = 0;
  for (;;) {
    const size_t colon = path.find(':', start);
    std::string dir = path.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    if (dir.empty()) dir = ".";
    const std::string cand = dir + "/" + program;
    if (executable(cand)) return cand;
    if (colon == std::string::npos) return "";
    start = colon + 1;
  }
}

std::string one_line_utf8(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      out += (c < 0x20 || c == 0x7f) ? ' ' : static_cast<char>(c);
      ++i;
      continue;
    }
    // A well-formed sequence (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF) is kept.
    size_t n = 0;
    unsigned lo = 0x80, hi = 0xbf;
    if (c >= 0xc2 && c <= 0xdf) n = 1;
    else if (c >= 0xe0 && c <= 0xef) n = 2, lo = c == 0xe0 ? 0xa0 : 0x80, hi = c == 0xed ? 0x9f : 0xbf;
    else if (c >= 0xf0 && c <= 0xf4) n = 3, lo = c == 0xf0 ? 0x90 : 0x80, hi = c == 0xf4 ? 0x8f : 0xbf;
    bool good = n > 0;
    for (size_t k = 1; good && k <= n; ++k) {
      if (i + k >= s.size()) {
        good = false;
        break;
      }
      const auto d = static_cast<unsigned char>(s[i + k]);
      const unsigned l = k == 1 ? lo : 0x80, h = k == 1 ? hi : 0xbf;
      good = d >= l && d <= h;
    }
    if (good) {
      out.append(s, i, n + 1);
      i += n + 1;
    } else {
      out += '?';
      ++i;
    }
  }
  return out;
}

std::string file_tail(const std::string& path, size_t max_lines, size_t max_chars) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 16384);
  in.seekg(from);
  std::string text(static_cast<size_t>(size - from), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  std::vector<std::string> lines;
  size_t end = text.size();
  while (end > 0 && lines.size() < max_lines) {
    const size_t nl = text.rfind('\n', end - 1);
    const size_t begin = nl == std::string::npos ? 0 : nl + 1;
    std::string line = text.substr(begin, end - begin);
    // A read that started mid-file: its first line is a fragment, left out.
    const bool fragment = nl == std::string::npos && from > 0;
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    size_t lead = 0;
    while (lead < line.size() && std::isspace(static_cast<unsigned char>(line[lead]))) ++lead;
    line.erase(0, lead);
    if (!line.empty() && !fragment) lines.insert(lines.begin(), line);
    if (nl == std::string::npos) break;
    end = nl;
  }
  std::string out;
  for (size_t i = 0; i < lines.size(); ++i) out += (i ? " | " : "") + lines[i];
  out = one_line_utf8(out);
  if (out.size() > max_chars) {
    size_t cut = out.size() - max_chars;
    while (cut < out.size() && (static_cast<unsigned char>(out[cut]) & 0xc0) == 0x80) ++cut;  // a whole character
    out = "..." + out.substr(cut);
  }
  return out;
}

std::string TempDir::base() {
  const char* t = std::getenv("TMPDIR");
  return t && *t ? std::string(t) : std::string("/tmp");
}

TempDir::TempDir(const std::string& prefix) {
  std::string tmpl = base() + "/" + prefix + "XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (!::mkdtemp(buf.data()))
    throw std::runtime_error("cannot create a temporary folder " + tmpl + ": " + std::strerror(errno));
  path_ = buf.data();
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace fb
