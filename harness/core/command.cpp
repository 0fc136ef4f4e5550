// External commands (declared in harness/core/command.hpp): the template's
// word splitting, the program lookup, the start-up measurement, the one-line
// errors, the provenance list.
#include "harness/core/paths.hpp"
#include "harness/core/command.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <set>
#include <sstream>

#include "harness/core/errors.hpp"
#include "harness/core/util.hpp"

namespace fb {

namespace {

bool placeholder_char(char c) { return (c >= 'a' && c <= 'z') || c == '_' || (c >= '0' && c <= '9'); }

std::string join_names(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& n : v) s += (s.empty() ? "{" : ", {") + n + "}";
  return s;
}

}  // namespace

CommandTemplate::CommandTemplate(const std::string& text, const std::vector<std::string>& allowed,
                                 const std::string& where)
    : text_(text) {
  auto fail = [&](size_t at, const std::string& what) {
    throw InputError(where, what + " at character " + std::to_string(at + 1) + " of \"" + text + "\"");
  };
  enum class Q { None, Single, Double } q = Q::None;
  std::vector<Piece> word;
  bool in_word = false;  // a word has started (also an empty quoted one)
  auto add = [&](bool ph, const std::string& s) {
    if (!ph && !word.empty() && !word.back().placeholder) word.back().text += s;
    else word.push_back({ph, s});
  };
  auto end_word = [&] {
    if (in_word) words_.push_back(std::move(word));
    word.clear();
    in_word = false;
  };
  size_t quote_at = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    // Placeholders and literal braces, in every quoting.
    if (c == '{') {
      in_word = true;
      if (i + 1 < text.size() && text[i + 1] == '{') {
        add(false, "{");
        ++i;
        continue;
      }
      size_t j = i + 1;
      while (j < text.size() && placeholder_char(text[j])) ++j;
      if (j >= text.size() || text[j] != '}' || j == i + 1)
        fail(i, "a '{' that starts no placeholder (write {{ for a literal brace; placeholders: " + join_names(allowed) +
                    ")");
      const std::string name = text.substr(i + 1, j - i - 1);
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end())
        fail(i, "unknown placeholder {" + name + "} (this component has " + join_names(allowed) + ")");
      add(true, name);
      i = j;
      continue;
    }
    if (c == '}') {
      if (i + 1 < text.size() && text[i + 1] == '}') {
        in_word = true;
        add(false, "}");
        ++i;
        continue;
      }
      fail(i, "a lone '}' (write }} for a literal brace)");
    }
    if (q == Q::Single) {
      if (c == '\'') q = Q::None;
      else add(false, std::string(1, c));
      continue;
    }
    if (q == Q::Double) {
      if (c == '"') {
        q = Q::None;
      } else if (c == '\\' && i + 1 < text.size() && std::strchr("\"\\$`", text[i + 1])) {
        add(false, std::string(1, text[++i]));
      } else if (c == '$' || c == '`') {
        fail(i, std::string("'") + c + "' inside double quotes: featbench runs no shell, nothing is expanded " +
                    "(write \\" + c + " for the character, or run sh -c '...')");
      } else {
        add(false, std::string(1, c));
      }
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\n') {
      end_word();
      continue;
    }
    if (c == '\'' || c == '"') {
      q = c == '\'' ? Q::Single : Q::Double;
      quote_at = i;
      in_word = true;
      continue;
    }
    if (c == '\\') {
      if (i + 1 >= text.size()) fail(i, "a backslash at the end");
      in_word = true;
      add(false, std::string(1, text[++i]));
      continue;
    }
    if (std::strchr("|&;<>()$`", c))
      fail(i, std::string("an unquoted '") + c +
                  "': featbench runs the command without a shell (quote the character, or write a pipeline as "
                  "sh -c 'tool \"$1\" | post > \"$2\"' sh {image} {out})");
    in_word = true;
    add(false, std::string(1, c));
  }
  if (q != Q::None) fail(quote_at, std::string("an unclosed ") + (q == Q::Single ? "'" : "\""));
  end_word();
  if (words_.empty())
    throw InputError(where, "empty command (set the command to run, e.g. \"python3 mydet.py {image} {out}\")");
  for (const auto& p : words_.front())
    if (p.placeholder)
      throw InputError(where, "the program (the first word of \"" + text + "\") cannot be a placeholder");
  program_ = words_.front().empty() ? std::string() : words_.front().front().text;
  if (program_.empty()) throw InputError(where, "the program (the first word of \"" + text + "\") is empty");
}

std::vector<std::string> CommandTemplate::expand(const std::map<std::string, std::string>& values) const {
  std::vector<std::string> argv;
  for (const auto& w : words_) {
    std::string s;
    for (const auto& p : w) {
      if (!p.placeholder) {
        s += p.text;
        continue;
      }
      const auto it = values.find(p.text);
      if (it == values.end()) throw std::logic_error("command template: no value for {" + p.text + "}");
      s += it->second;
    }
    argv.push_back(std::move(s));
  }
  return argv;
}

bool CommandTemplate::uses(const std::string& placeholder) const {
  for (const auto& w : words_)
    for (const auto& p : w)
      if (p.placeholder && p.text == placeholder) return true;
  return false;
}

std::string shell_quote(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=./:@%,") ==
                        std::string::npos)
    return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string shell_join(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + shell_quote(a);
  return s;
}

std::vector<std::string> noop_command_for(const std::string& program_path) {
  std::string b = path_base(program_path);
  // python3.11 -> python, nodejs -> node
  while (!b.empty() && (std::isdigit(static_cast<unsigned char>(b.back())) || b.back() == '.')) b.pop_back();
  if (b == "python" || b == "pypy") return {program_path, "-c", "pass"};
  if (b == "sh" || b == "bash" || b == "dash" || b == "zsh" || b == "ksh") return {program_path, "-c", ":"};
  if (b == "perl" || b == "ruby") return {program_path, "-e", "1"};
  if (b == "node" || b == "nodejs" || b == "julia" || b == "Rscript") return {program_path, "-e", "0"};
  return {};
}

// ---- the provenance list ----

namespace {
std::mutex g_noted_mu;
json& noted() {
  static json j = json::array();
  return j;
}
std::set<std::string>& noted_keys() {
  static std::set<std::string> s;
  return s;
}
void note(const std::string& key, json entry) {
  std::lock_guard<std::mutex> lock(g_noted_mu);
  if (noted_keys().insert(key).second) noted().push_back(std::move(entry));
}

}  // namespace

json process_start_json(const ProcessStart& s) {
  json j = json::object();
  if (s.empty_ms >= 0) j["empty"] = {{"command", s.empty_command}, {"median_ms", s.empty_ms}, {"runs", s.empty_runs}};
  if (s.noop_ms >= 0) j["noop"] = {{"command", s.noop_command}, {"median_ms", s.noop_ms}, {"runs", s.noop_runs}};
  return j;
}

json external_commands() {
  std::lock_guard<std::mutex> lock(g_noted_mu);
  return noted();
}

void reset_external_commands() {
  std::lock_guard<std::mutex> lock(g_noted_mu);
  noted() = json::array();
  noted_keys().clear();
}

// ---- one component's command ----

namespace {

std::string field(const std::string& where, const std::string& name) {
  return where.empty() ? name : where + "." + name;
}

// The argv of the start-up command a spec asks for (empty: none).
std::vector<std::string> startup_argv(const ExternalCommand::Spec& spec, const std::string& program,
                                      const std::string& where) {
  if (spec.startup == "none") return {};
  if (spec.startup == "auto" || spec.startup.empty()) return noop_command_for(program);
  const CommandTemplate t(spec.startup, {}, field(where, "startup_command"));
  std::vector<std::string> argv = t.expand({});
  const std::string p = find_program(argv[0]);
  if (p.empty())
    throw InputError(field(where, "startup_command"), "program '" + argv[0] + "' not found" +
                                                          (argv[0].find('/') == std::string::npos ? " on PATH" : ""));
  argv[0] = p;
  return argv;
}

// Median wall time of calls of argv through run_process, each in a fresh
// folder (as a real call), after one unmeasured call (which fills the page
// cache): 5 calls, or 3 when the first measured one takes over 0.25 s
// (Python importing OpenCV takes about a second).
double time_empty_calls(const std::vector<std::string>& argv, int* runs, const std::string& what) {
  std::vector<double> ms;
  *runs = 5;
  for (int r = 0; r <= *runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    {
      TempDir dir("featbench-cmd-");
      ProcessOptions o;
      o.stdout_path = dir.path() + "/stdout.txt";
      o.stderr_path = dir.path() + "/stderr.txt";
      o.timeout_s = 60;
      const ProcessResult res = run_process(argv, o);
      if (!res.ok())
        throw std::runtime_error(
            "the start-up command " + shell_join(argv) + " (" + what + ") failed" +
            (res.end == ProcessResult::End::Exited ? " with status " + std::to_string(res.exit_code) : std::string()) +
            [&] {
              const std::string t = file_tail(o.stderr_path);
              return t.empty() ? std::string() : "; stderr: " + t;
            }());
    }
    if (r > 0) ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (r == 1 && ms[0] > 250) *runs = 3;
  }
  return median(ms);
}

// "SIGSEGV" (sigabbrev_np is thread-safe; strsignal is not everywhere).
std::string signal_text(int sig) {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 32))
  if (const char* a = ::sigabbrev_np(sig)) return std::string("SIG") + a;
#endif
  return "signal " + std::to_string(sig);
}

}  // namespace

void ExternalCommand::check(const Spec& spec, const std::vector<std::string>& placeholders, const std::string& where) {
  const CommandTemplate t(spec.command, placeholders, field(where, "command"));
  if (find_program(t.program()).empty())
    throw InputError(field(where, "command"),
                     "program '" + t.program() + "' not found" +
                         (t.program().find('/') == std::string::npos ? " on PATH" : " (or not executable)"));
  if (!std::isfinite(spec.timeout_s) || spec.timeout_s < 0)
    throw InputError(field(where, "timeout_s"), "expected a number of seconds >= 0 (0: none)");
  startup_argv(spec, find_program(t.program()), where);
}

ExternalCommand::ExternalCommand(const std::string& kind, const Spec& spec,
                                 const std::vector<std::string>& placeholders,
                                 const std::map<std::string, std::string>& example, const std::string& where)
    : timeout_s_(spec.timeout_s) {
  check(spec, placeholders, where);
  tpl_ = CommandTemplate(spec.command, placeholders, field(where, "command"));
  program_ = find_program(tpl_.program());
  // Its name in messages: the program and its first fixed argument (the script).
  const std::vector<std::string> shown = tpl_.expand([&] {
    std::map<std::string, std::string> v;
    for (const auto& p : placeholders) v[p] = "{" + p + "}";
    return v;
  }());
  short_ = shell_quote(path_base(shown[0]));
  if (shown.size() > 1 && shown[1].find('{') == std::string::npos && shown[1].rfind('-', 0) != 0)
    short_ += " " + shell_quote(shown[1]);

  const std::string empty = find_program("true");
  if (!empty.empty()) {
    start_.empty_command = empty;
    start_.empty_ms = time_empty_calls({empty}, &start_.empty_runs, "the empty command");
  }
  const std::vector<std::string> noop = startup_argv(spec, program_, where);
  if (!noop.empty()) {
    start_.noop_command = shell_join(noop);
    start_.noop_ms = time_empty_calls(noop, &start_.noop_runs, "startup_command");
  }

  std::vector<std::string> ex = tpl_.expand(example);
  ex[0] = program_;
  std::ostringstream timeout;
  timeout << spec.timeout_s;
  note(kind + "\n" + spec.command + "\n" + timeout.str(), json{{"kind", kind},
                                                               {"command", spec.command},
                                                               {"program", program_},
                                                               {"example", shell_join(ex)},
                                                               {"timeout_s", spec.timeout_s},
                                                               {"process_start", process_start_json(start_)}});
}

std::string ExternalCommand::stderr_tail(const std::string& dir) { return file_tail(dir + "/stderr.txt"); }

void ExternalCommand::run(const std::map<std::string, std::string>& values, const std::string& dir) const {
  std::vector<std::string> argv = tpl_.expand(values);
  argv[0] = program_;
  ProcessOptions o;
  o.stdout_path = dir + "/stdout.txt";
  o.stderr_path = dir + "/stderr.txt";
  o.timeout_s = timeout_s_;
  const ProcessResult res = run_process(argv, o);
  this_thread_child_costs().start = start_;
  if (res.ok()) return;
  const std::string tail = file_tail(o.stderr_path);
  const std::string err = tail.empty() ? " (nothing on stderr)" : "; stderr: " + tail;
  using End = ProcessResult::End;
  std::ostringstream msg;
  msg << "command " << short_;
  switch (res.end) {
    case End::Exited: msg << " exited with status " << res.exit_code << err; break;
    case End::Signalled:
      msg << " was killed by signal " << res.signal << " (" << signal_text(res.signal) << ")" << err;
      break;
    case End::TimedOut:
      msg << " timed out after " << timeout_s_ << " s (timeout_s); its process group was killed" << err;
      break;
    case End::Cancelled: msg << " was stopped: featbench was interrupted"; break;
  }
  throw std::runtime_error(one_line_utf8(msg.str()));
}

}  // namespace fb
