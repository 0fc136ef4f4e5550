#pragma once
// Error types and the process exit codes they map to (documented in README.md).
#include <stdexcept>
#include <string>

namespace fb {

enum ExitCode : int {
  kExitOk = 0,            // run finished, every case succeeded
  kExitInternal = 1,      // unexpected internal error (a bug)
  kExitBadInput = 2,      // bad command line, suite, data file or report: nothing ran
  kExitCasesFailed = 3,   // run finished and the report is written, but some cases failed
  kExitWriteFailed = 4,   // results could not be written (no report left behind)
};

// Bad input from the user: a suite, a parameter, a file. The message names the
// JSON path, file or field and the offending value; it is printed as one line.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& msg) : std::runtime_error(msg) {}
  InputError(const std::string& where, const std::string& msg)
      : std::runtime_error(where.empty() ? msg : where + ": " + msg) {}
};

}  // namespace fb
