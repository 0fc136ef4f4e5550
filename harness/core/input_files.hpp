#pragma once
// The input files a run read (images, homographies, disparity maps, ...), for
// the report's provenance: each file's path, size and SHA-256, so that two
// reports on "the same data" can be checked to be on the same bytes, and the
// root directory of each dataset read from disk. Loaders call note_input_file
// for every file whose bytes go into a result; the runner resets the list at
// the start of a run and writes input_files_json() into provenance.
// Thread-safe; a file read twice (by two tasks) is hashed once.
#include <nlohmann/json.hpp>

#include <string>

namespace fb {

// Hashes `path` (once per run) and records it; throws InputError naming the
// file when it cannot be read.
void note_input_file(const std::string& path);
// Records the root directory of a dataset read from disk ("homography-sequences").
void note_input_root(const std::string& dataset, const std::string& root);
// {"files": [{"path", "bytes", "sha256"}...] sorted by path, "roots": [{"dataset", "root"}...] sorted}.
nlohmann::json input_files_json();
void reset_input_files();

}  // namespace fb
