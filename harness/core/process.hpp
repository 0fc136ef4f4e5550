#pragma once
// Child processes run by components (the external-command components, README:
// "External commands"). One argv, never through a shell; the child gets its
// own process group, /dev/null as stdin, its stdout and stderr in files, the
// default signal dispositions, an empty signal mask and no descriptor of
// featbench's but 0, 1, 2. A call waits for the child with a timeout; at the
// timeout (or when featbench is interrupted, cancel_processes()) the whole
// process group gets SIGTERM, then SIGKILL after a grace period. When the
// child has exited, whatever is left in its group (a background helper) gets
// SIGKILL before the child is reaped: nothing a call started outlives it,
// unless it left the group (setsid). Thread-safe: posix_spawn (no code of
// ours runs between fork and exec), per-call files, no shared state but the
// table of running process groups that the interruption handler reads.
#include <string>
#include <vector>

namespace fb {

struct ProcessOptions {
  std::string stdout_path;    // the child's stdout, created or truncated; empty: /dev/null
  std::string stderr_path;    // the child's stderr, likewise
  std::string cwd;            // its working directory; empty: featbench's
  double timeout_s = 0;       // wall-clock limit of the call; 0: none
  double kill_grace_s = 0.5;  // SIGTERM to SIGKILL, after a timeout or a cancellation
};

struct ProcessResult {
  enum class End { Exited, Signalled, TimedOut, Cancelled };
  End end = End::Exited;
  int exit_code = -1;              // End::Exited
  int signal = 0;                  // End::Signalled: the signal that ended it
  double wall_ms = 0;              // from the spawn to the exit being seen
  double user_ms = 0, sys_ms = 0;  // wait4's usage: the child and the descendants it waited for
  bool ok() const { return end == End::Exited && exit_code == 0; }
  double cpu_ms() const { return user_ms + sys_ms; }
};

// Runs argv[0] (a path: no PATH search here, see find_program) with argv.
// Throws std::runtime_error when it cannot be started (the message names the
// program and the system's reason). Adds the child's CPU and wall time to
// this thread's ChildCosts. After cancel_processes() it starts nothing and
// returns End::Cancelled.
ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& opt);

// The executable file `program` names: itself when it contains a '/', else
// the first executable match in $PATH (as execvp searches; an empty entry is
// the working directory). Empty when there is none.
std::string find_program(const std::string& program);

// The last `max_lines` non-empty lines of a text file (read from its last
// 16 KiB), joined with " | " on one line; control characters become spaces,
// invalid UTF-8 becomes '?', and beyond `max_chars` only the end is kept,
// after "...". Empty when the file is empty or unreadable.
std::string file_tail(const std::string& path, size_t max_lines = 3, size_t max_chars = 300);

// Text made safe for one line of a record: control characters to spaces,
// invalid UTF-8 to '?'.
std::string one_line_utf8(const std::string& s);

// A new private folder (mkdtemp under $TMPDIR, else /tmp) removed with its
// content when the object goes. Throws std::runtime_error when it cannot be
// created.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "featbench-");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  // Where TempDir puts its folders ($TMPDIR, else /tmp).
  static std::string base();

 private:
  std::string path_;
};

// Every running and future run_process ends its child (SIGTERM, SIGKILL
// after the grace) and returns End::Cancelled. Async-signal-safe (it sets a
// flag): featbench's SIGINT/SIGTERM handler calls it, so that a cancelled run
// stops within its 2 s.
void cancel_processes();
bool processes_cancelled();
// SIGKILL to the process group of every child running now. Async-signal-safe:
// for a handler, or a watchdog, about to _exit.
void kill_processes_now();
// Process groups of children running now (for tests).
std::vector<int> running_process_groups();

// What this thread's child processes cost: running totals that run_process
// adds to and timed_repetitions (harness/core/timed.hpp) reads before and
// after each call, since a child's CPU time is invisible to this thread's
// CPU clock.
// The start-up cost of the command a component runs, measured once per
// component instance (harness/core/command.hpp): the median wall time of a
// call of an empty command through run_process (a fresh folder, the spawn,
// the wait, the reap) and, for an interpreter, of the interpreter doing
// nothing. Negative: not measured.
struct ProcessStart {
  double empty_ms = -1;
  std::string empty_command;  // "/usr/bin/true"
  int empty_runs = 0;         // calls the median is taken over
  double noop_ms = -1;
  std::string noop_command;  // "/usr/bin/python3 -c pass", or empty
  int noop_runs = 0;
};

struct ChildCosts {
  double cpu_ms = 0;   // user + system (wait4)
  double wall_ms = 0;  // spawn to exit
  long processes = 0;
  ProcessStart start;  // set by the component whose command ran last
};
ChildCosts& this_thread_child_costs();

}  // namespace fb
