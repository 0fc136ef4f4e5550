#pragma once
// hpatches-benchmark's split definitions and precomputed task files
// (github.com/hpatches/hpatches-benchmark, read at commit
// e0c993c7756d26129fef47f752f79e4cfe6681aa: tasks/splits/splits.json,
// tasks/verif_*_split-X.csv, tasks/retr_*_split-X.csv, python/utils/tasks.py):
//  - splits.json: {"a": {"name": "a", "test": [seq...], "train": [seq...]},
//    ... "b", "c", "illum", "view", "full"}; the benchmark evaluates on a
//    split's "test" sequences;
//  - verif_pos_split-X.csv, verif_neg_intra_split-X.csv,
//    verif_neg_inter_split-X.csv: header "s1,t1,idx1,s2,t2,idx2", one pair a
//    line: sequence, image id (0 = ref, k = target image k of the jitter
//    being scored: tasks.py's id2t, 0..5) and patch index (0-based, the row of
//    the patch in the sequence's stacks);
//  - retr_queries_split-X.csv, retr_distractors_split-X.csv: header "s,idx",
//    reference patches (image 0).
// Rows are positional (tasks.py reads them with pandas and indexes columns by
// position): featbench requires exactly these headers.
#include <string>
#include <vector>

namespace fb {

struct HPatchesSplit {
  std::string name;
  std::vector<std::string> test;  // in the file's order
  std::string source;             // the splits.json read, or "builtin:hpatches-benchmark@e0c993c"
};

// The split names of hpatches-benchmark: a, b, c, illum, view, full.
const std::vector<std::string>& hpatches_split_names();
// The test sequences of a named split as embedded in featbench (copied from
// hpatches-benchmark e0c993c tasks/splits/splits.json: a, b, c, illum, view;
// full = illum followed by view, the 116 sequences). Throws InputError for
// another name.
HPatchesSplit builtin_hpatches_split(const std::string& name);
// The split `name` of a splits.json file. Throws InputError naming the file
// (missing, not JSON, no such split, "test" not a list of names).
HPatchesSplit read_hpatches_split(const std::string& file, const std::string& name);

// A patch named by a task file: sequence (index into the names given to the
// reader), image id 0..5 and patch index; line: its 1-based line in the file.
struct HPatchesPatchRef {
  int seq = 0, image = 0, index = 0, line = 0;
};
struct HPatchesPairRef {
  HPatchesPatchRef a, b;
};

// The task files of split `split` under tasks_dir.
std::string hpatches_task_file(const std::string& tasks_dir, const std::string& kind, const std::string& split);
// kind: "verif_pos", "verif_neg_intra", "verif_neg_inter", "retr_queries", "retr_distractors".

// Read a verification / retrieval CSV. Sequence names are looked up in
// `names` (the release's sequences). Throws InputError "file:line: ..." for a
// wrong header, a wrong field count, a field that is not a non-negative
// integer, an image id outside 0..5, or a sequence not in `names`; "file:
// ..." when it cannot be opened.
std::vector<HPatchesPairRef> read_hpatches_verification_csv(const std::string& file,
                                                            const std::vector<std::string>& names);
std::vector<HPatchesPatchRef> read_hpatches_retrieval_csv(const std::string& file,
                                                          const std::vector<std::string>& names);
// Throws InputError "file:line: patch index I is not in SEQ (N patches)" for
// the first ref whose index is not below counts[seq].
void check_hpatches_refs(const std::string& file, const std::vector<HPatchesPatchRef>& refs,
                         const std::vector<int>& counts, const std::vector<std::string>& names);

// Writers in the same layouts (test fixtures); names[seq] gives the sequence name.
void write_hpatches_verification_csv(const std::string& file, const std::vector<HPatchesPairRef>& pairs,
                                     const std::vector<std::string>& names);
void write_hpatches_retrieval_csv(const std::string& file, const std::vector<HPatchesPatchRef>& refs,
                                  const std::vector<std::string>& names);

}  // namespace fb
