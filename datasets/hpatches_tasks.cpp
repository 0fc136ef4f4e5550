#include "datasets/hpatches_tasks.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "harness/core/errors.hpp"
#include "harness/core/input_files.hpp"

namespace fb {
namespace {

// hpatches-benchmark commit e0c993c7756d26129fef47f752f79e4cfe6681aa,
// tasks/splits/splits.json (identical to python/utils/splits.json and
// matlab/data/splits.json there): the "test" list of each split, in the
// file's order. illum = every i_ sequence, view = every v_ sequence; the
// file's "full" holds the same 116 names in another order.
const char* const kBuiltin[][2] = {
    {"a", "i_ajuntament i_resort i_table i_troulos i_bologna i_lionnight i_porta i_zion i_brooklyn i_fruits "
          "i_books i_bridger i_whitebuilding i_kurhaus i_salon i_autannes i_tools i_santuario i_fog i_nijmegen "
          "v_courses v_coffeehouse v_abstract v_feast v_woman v_talent v_tabletop v_bees v_strand v_fest "
          "v_yard v_underground v_azzola v_eastsouth v_yuri v_soldiers v_man v_pomegranate v_birdwoman "
          "v_busstop "},
    {"b", "i_fruits i_melon i_castle i_resort i_chestnuts i_kions i_kurhaus i_autannes i_duda i_partyfood "
          "i_ski i_dome i_greenhouse i_pencils i_porta i_lionday i_school i_bridger i_village i_fog "
          "v_astronautis v_bip v_charing v_woman v_feast v_yard v_churchill v_graffiti v_london v_sunseason "
          "v_posters v_bees v_apprentices v_birdwoman v_colors v_laptop v_there v_adam v_underground v_war "},
    {"c", "i_ski i_table i_troulos i_melon i_tools i_kions i_londonbridge i_nijmegen i_boutique i_parking "
          "i_steps i_fog i_leuven i_dc i_partyfood i_pool i_castle i_bologna i_smurf i_crownnight v_azzola "
          "v_tempera v_machines v_coffeehouse v_graffiti v_artisans v_maskedman v_talent v_bees v_dirtywall "
          "v_blueprint v_war v_adam v_pomegranate v_busstop v_weapons v_gardens v_feast v_man v_wounded "},
    {"illum", "i_crownnight i_table i_objects i_nescafe i_nijmegen i_whitebuilding i_porta i_santuario i_dc "
              "i_castle i_steps i_contruction i_melon i_yellowtent i_miniature i_troulos i_veggies i_zion "
              "i_gonnenberg i_autannes i_boutique i_fruits i_pool i_fog i_fenis i_village i_ajuntament i_partyfood "
              "i_kurhaus i_school i_chestnuts i_smurf i_indiana i_pinard i_lionnight i_kions i_ski i_greenhouse "
              "i_ktirio i_tools i_toy i_bridger i_lionday i_brooklyn i_crownday i_londonbridge i_greentea i_leuven "
              "i_nuts i_resort i_bologna i_duda i_dome i_pencils i_books i_parking i_salon "},
    {"view", "v_circus v_charing v_colors v_astronautis v_maskedman v_talent v_london v_underground v_coffeehouse "
             "v_calder v_grace v_yard v_dogman v_laptop v_eastsouth v_boat v_strand v_busstop v_artisans "
             "v_machines v_soldiers v_home v_wapping v_wounded v_weapons v_adam v_there v_vitro v_cartooncity "
             "v_abstract v_dirtywall v_beyus v_apprentices v_sunseason v_wall v_war v_bricks v_fest v_churchill "
             "v_blueprint v_tempera v_samples v_man v_bees v_pomegranate v_bip v_feast v_azzola v_woman v_yuri "
             "v_posters v_bird v_graffiti v_bark v_wormhole v_tabletop v_courses v_birdwoman v_gardens "},
};

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::string where(const std::string& file, int line) { return file + ":" + std::to_string(line); }

std::vector<std::string> split_fields(std::string line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::vector<std::string> f;
  size_t b = 0;
  for (;;) {
    const size_t e = line.find(',', b);
    f.push_back(line.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return f;
}

int parse_index(const std::string& v, const std::string& file, int line, const char* field) {
  if (v.empty() || v.size() > 9 || !std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; }))
    throw InputError(where(file, line), std::string(field) + " \"" + v + "\" is not a non-negative integer");
  return std::stoi(v);
}

struct Reader {
  std::string file;
  std::map<std::string, int> seq;
  std::ifstream in;
  int line = 1;
  size_t width = 0;

  Reader(const std::string& f, const std::vector<std::string>& names, const std::string& header) : file(f), in(f) {
    if (!in) throw InputError(file, "cannot open the hpatches-benchmark task file");
    for (size_t i = 0; i < names.size(); ++i) seq[names[i]] = static_cast<int>(i);
    std::string h;
    if (!std::getline(in, h)) throw InputError(where(file, 1), "empty file, expected the header \"" + header + "\"");
    if (!h.empty() && h.back() == '\r') h.pop_back();
    if (h != header) throw InputError(where(file, 1), "header \"" + h + "\", expected \"" + header + "\"");
    width = split_fields(header).size();
  }
  // The next row's fields; false at the end (blank lines are skipped).
  bool next(std::vector<std::string>& f) {
    std::string l;
    while (std::getline(in, l)) {
      ++line;
      if (l.empty() || l == "\r") continue;
      f = split_fields(l);
      if (f.size() != width)
        throw InputError(where(file, line), std::to_string(f.size()) + " fields, expected " + std::to_string(width));
      return true;
    }
    return false;
  }
  HPatchesPatchRef ref(const std::string& s, const std::string* t, const std::string& idx) {
    HPatchesPatchRef r;
    r.line = line;
    const auto it = seq.find(s);
    if (it == seq.end()) throw InputError(where(file, line), "sequence \"" + s + "\" is not in the release");
    r.seq = it->second;
    if (t) {
      r.image = parse_index(*t, file, line, "image id");
      if (r.image > 5) throw InputError(where(file, line), "image id " + *t + " is not in 0..5 (0 = ref)");
    }
    r.index = parse_index(idx, file, line, "patch index");
    return r;
  }
};

void write_or_throw(std::ofstream& out, const std::string& file) {
  if (!out) throw std::runtime_error(file + ": cannot write");
}

}  // namespace

const std::vector<std::string>& hpatches_split_names() {
  static const std::vector<std::string> v = {"a", "b", "c", "illum", "view", "full"};
  return v;
}

HPatchesSplit builtin_hpatches_split(const std::string& name) {
  HPatchesSplit s{name, {}, "builtin:hpatches-benchmark@e0c993c"};
  for (const auto& e : kBuiltin)
    if (name == e[0] || (name == "full" && (std::string(e[0]) == "illum" || std::string(e[0]) == "view")))
      for (const std::string& w : words(e[1])) s.test.push_back(w);
  if (s.test.empty())
    throw InputError("split \"" + name + "\" is not one of hpatches-benchmark's: a, b, c, illum, view, full");
  return s;
}

HPatchesSplit read_hpatches_split(const std::string& file, const std::string& name) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot open the splits file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw InputError(file, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains(name)) throw InputError(file, "no split \"" + name + "\"");
  const nlohmann::json& s = j[name];
  if (!s.is_object() || !s.contains("test") || !s["test"].is_array())
    throw InputError(file, "split \"" + name + "\" has no \"test\" list");
  HPatchesSplit out{name, {}, file};
  for (const auto& v : s["test"]) {
    if (!v.is_string()) throw InputError(file, "split \"" + name + "\": \"test\" holds a non-string " + v.dump());
    out.test.push_back(v.get<std::string>());
  }
  if (out.test.empty()) throw InputError(file, "split \"" + name + "\" has an empty \"test\" list");
  note_input_file(file);
  return out;
}

std::string hpatches_task_file(const std::string& tasks_dir, const std::string& kind, const std::string& split) {
  return tasks_dir + "/" + kind + "_split-" + split + ".csv";
}

std::vector<HPatchesPairRef> read_hpatches_verification_csv(const std::string& file,
                                                            const std::vector<std::string>& names) {
  Reader r(file, names, "s1,t1,idx1,s2,t2,idx2");
  std::vector<HPatchesPairRef> out;
  for (std::vector<std::string> f; r.next(f);) out.push_back({r.ref(f[0], &f[1], f[2]), r.ref(f[3], &f[4], f[5])});
  note_input_file(file);
  return out;
}

std::vector<HPatchesPatchRef> read_hpatches_retrieval_csv(const std::string& file,
                                                          const std::vector<std::string>& names) {
  Reader r(file, names, "s,idx");
  std::vector<HPatchesPatchRef> out;
  for (std::vector<std::string> f; r.next(f);) out.push_back(r.ref(f[0], nullptr, f[1]));
  note_input_file(file);
  return out;
}

void check_hpatches_refs(const std::string& file, const std::vector<HPatchesPatchRef>& refs,
                         const std::vector<int>& counts, const std::vector<std::string>& names) {
  for (const HPatchesPatchRef& r : refs)
    if (r.index >= counts[r.seq])
      throw InputError(where(file, r.line), "patch index " + std::to_string(r.index) + " is not in " + names[r.seq] +
                                                " (" + std::to_string(counts[r.seq]) + " patches)");
}

void write_hpatches_verification_csv(const std::string& file, const std::vector<HPatchesPairRef>& pairs,
                                     const std::vector<std::string>& names) {
  std::ofstream out(file);
  out << "s1,t1,idx1,s2,t2,idx2\n";
  for (const HPatchesPairRef& p : pairs)
    out << names[p.a.seq] << ',' << p.a.image << ',' << p.a.index << ',' << names[p.b.seq] << ',' << p.b.image << ','
        << p.b.index << '\n';
  write_or_throw(out, file);
}

void write_hpatches_retrieval_csv(const std::string& file, const std::vector<HPatchesPatchRef>& refs,
                                  const std::vector<std::string>& names) {
  std::ofstream out(file);
  out << "s,idx\n";
  for (const HPatchesPatchRef& r : refs) out << names[r.seq] << ',' << r.index << '\n';
  write_or_throw(out, file);
}

}  // namespace fb
