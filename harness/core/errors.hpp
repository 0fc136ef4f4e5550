#pragma once
// Error types and the process exit codes they map to (documented in README.md).
#include <stdexcept>
#include <string>

namespace fb {

enum ExitCode : int {
  kExitOk = 0,           // run finished, every case succeeded
  kExitInternal = 1,     // unexpected internal error (a bug)
  kExitBadInput = 2,     // bad command line, suite, data file or report: nothing ran
  kExitCasesFailed = 3,  // run finished and the report is written, but some cases failed
  kExitWriteFailed = 4,  // results could not be written (no report left behind)
  // Interrupted by SIGINT / SIGTERM: 128 + the signal (130, 143), as shells report
  // it; no report is written and an existing one at --out is left as it was.
  kExitInterruptedBase = 128,
};

// Bad input from the user: a suite, a parameter, a file. The message names the
// JSON path, file or field and the offending value; it is printed as one line.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& msg) : std::runtime_error(msg) {}
  InputError(const std::string& where, const std::string& msg)
      : std::runtime_error(where.empty() ? msg : where + ": " + msg) {}
};

// A broken precondition of a call (a wrong image type, an index out of range,
// an implementation breaking its interface's contract): a bug in the caller or
// the component, not bad user input. expects() and precondition_failed() are
// the one way featbench states a precondition (no CV_Assert, no bare
// invalid_argument). The other error types: InputError for the user's input
// (exit 2); std::runtime_error for a failure of the system or a library at run
// time (a write, an empty result); std::logic_error for featbench's own
// invariants. A component call that throws fails its case with the message.
class PreconditionError : public std::invalid_argument {
 public:
  explicit PreconditionError(const std::string& msg) : std::invalid_argument(msg) {}
};
[[noreturn]] inline void precondition_failed(const std::string& what) { throw PreconditionError(what); }
// `what` is a literal, so a check that holds costs a branch; build a message
// with values only on the failing path (if (!ok) precondition_failed(...)).
inline void expects(bool ok, const char* what) {
  if (!ok) precondition_failed(what);
}

// A run stopped by SIGINT or SIGTERM (harness/app/runner.hpp: install_interrupt_handlers).
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal)
      : std::runtime_error(std::string("interrupted by ") + (signal == 2    ? "SIGINT"
                                                             : signal == 15 ? "SIGTERM"
                                                                            : "a signal")),
        signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

}  // namespace fb
