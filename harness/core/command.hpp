#pragma once
// External commands: a command template from a suite ("python3 mydet.py
// {image} {out}"), split into words once, expanded per call and run through
// run_process (harness/core/process.hpp), with the start-up cost measured
// once per instance. Used by the `command` components (detectors/command.cpp,
// descriptors/command.cpp; README: "External commands").
#include <map>
#include <string>
#include <vector>

#include "harness/core/params.hpp"
#include "harness/core/process.hpp"

namespace fb {

// A command line split into words as a POSIX shell splits them (blanks
// separate words; '...' is literal; "..." is literal but for \" \\ \$ \`;
// a backslash outside quotes escapes the next character), but never run by
// a shell: nothing is expanded, and an unquoted | & ; < > ( ) $ or ` is
// refused, since without a shell it would not mean what it says (a pipeline
// is written `sh -c 'tool "$1" | post > "$2"' sh {image} {out}`).
// Placeholders {name} are replaced inside the words after splitting, so a
// path with blanks or quotes stays one argument; {{ and }} are literal braces.
class CommandTemplate {
 public:
  CommandTemplate() = default;
  // Throws InputError(where, ...) for unbalanced quotes, a refused
  // character, an unknown placeholder (not in `allowed`), an empty command,
  // or a placeholder in the first word (the program).
  CommandTemplate(const std::string& text, const std::vector<std::string>& allowed, const std::string& where);
  // The argv: every placeholder replaced by its value (all must be given).
  std::vector<std::string> expand(const std::map<std::string, std::string>& values) const;
  const std::string& program() const { return program_; }
  const std::string& text() const { return text_; }
  bool uses(const std::string& placeholder) const;

 private:
  struct Piece {
    bool placeholder = false;
    std::string text;
  };
  std::string text_, program_;
  std::vector<std::vector<Piece>> words_;
};

// A word quoted for a POSIX shell when it needs it (for messages and the
// report: the text a user can paste into a terminal).
std::string shell_quote(const std::string& word);
std::string shell_join(const std::vector<std::string>& argv);

// One component's command: the template, its program found on PATH, a
// per-call timeout, and the start-up cost.
class ExternalCommand {
 public:
  // What a suite sets (the `command` components' common parameters).
  struct Spec {
    std::string command;           // the template
    double timeout_s = 60;         // per call; 0: none
    std::string startup = "auto";  // "auto", "none", or a command without placeholders
  };
  // Checks a spec without running anything: the template, the program on
  // PATH, the start-up command. Throws InputError naming `where` (the
  // component's params path, e.g. "$.tasks[0].detectors[0].params") and the
  // field: "...params.command: program 'mydet' not found on PATH".
  static void check(const Spec& spec, const std::vector<std::string>& placeholders, const std::string& where);
  // Checks, then measures the start-up cost (the median of 5 calls of each
  // empty command, after one unmeasured call) and notes the command for the
  // report's provenance (external_commands()), with `example` (placeholder ->
  // value) expanded as the example command line. `kind` is the component's
  // kind ("detector2d").
  ExternalCommand(const std::string& kind, const Spec& spec, const std::vector<std::string>& placeholders,
                  const std::map<std::string, std::string>& example, const std::string& where = "");
  // Runs the command once with these values, in featbench's working
  // directory, its stdout and stderr in files in `dir`. Throws
  // std::runtime_error with one line when it exits non-zero (the status and
  // the end of its stderr), is killed by a signal, times out (and its
  // process group is killed), or featbench is interrupted.
  void run(const std::map<std::string, std::string>& values, const std::string& dir) const;
  // The tail of the stderr of a run in `dir`, for messages about its output.
  static std::string stderr_tail(const std::string& dir);
  const ProcessStart& start() const { return start_; }
  const std::string& program_path() const { return program_; }
  const CommandTemplate& command() const { return tpl_; }
  // "python3 det.py" (the program and its first fixed argument), to name the command in messages.
  const std::string& short_name() const { return short_; }

 private:
  CommandTemplate tpl_;
  std::string program_, short_;
  double timeout_s_ = 0;
  ProcessStart start_;
};

// The start-up command "auto" chooses for a program: "<program> -c pass" for
// python, "<program> -c :" for sh/bash/dash, and so on for a few
// interpreters (perl, ruby, node, Rscript, julia); empty for any other
// program (the empty command's figure is then the only one).
std::vector<std::string> noop_command_for(const std::string& program_path);

// The external commands the components built since the last reset, for the
// report's provenance ("external_commands"): one entry per (kind, command,
// timeout), the first instance's. Thread-safe.
json external_commands();
void reset_external_commands();
// {"empty": {command, median_ms, runs}, "noop": {...}}: the measured parts only.
json process_start_json(const ProcessStart& s);

}  // namespace fb
