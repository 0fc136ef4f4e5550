#pragma once
// Build provenance and the embedded default suite (generated at configure time).
namespace fb {
const char* build_git_commit();
const char* build_type();
const char* build_compiler();
const char* build_cxx_flags();
const char* featbench_version();
const char* default_suite_json();
}  // namespace fb
