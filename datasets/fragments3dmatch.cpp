// The fragments-3dmatch dataset (dataset3d): a 3DMatch scene folder read from
// disk (datasets/fragments3dmatch.hpp has the layout and the pose
// convention), its pairs the gt.log blocks, or featbench's own scene written
// in that layout first (`generate`).
#include "datasets/fragments3dmatch.hpp"

#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>

#include "harness/core/errors.hpp"
#include "harness/core/input_files.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"
#include "harness/core/util.hpp"
#include "datasets/images2d.hpp"
#include "harness/geometry/rigid.hpp"

namespace fb {

namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

std::string where(const std::string& path, int line) { return path + ":" + std::to_string(line); }

// The non-blank lines of a file with their numbers.
std::vector<std::pair<int, std::string>> text_lines(const std::string& path, const char* what) {
  std::ifstream in(path);
  if (!in) throw InputError(path, std::string("cannot read the ") + what);
  std::vector<std::pair<int, std::string>> out;
  std::string s;
  for (int n = 1; std::getline(in, s); ++n)
    if (s.find_first_not_of(" \t\r") != std::string::npos) out.emplace_back(n, s);
  return out;
}

std::vector<double> numbers(const std::string& s) {
  std::istringstream is(s);
  std::vector<double> v;
  std::string tok;
  while (is >> tok) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(x)) return {std::nan("")};
    v.push_back(x);
  }
  return v;
}

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// "i j n" of a block header; throws naming file:line.
void block_header(const std::string& path, int line, const std::string& s, int& i, int& j, int& n) {
  const std::vector<double> v = numbers(s);
  if (v.size() != 3 || !all_finite(v) || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]) ||
      v[2] != std::floor(v[2]))
    throw InputError(where(path, line), "expected a block header 'i j n' (three integers), got '" + s + "'");
  i = static_cast<int>(v[0]);
  j = static_cast<int>(v[1]);
  n = static_cast<int>(v[2]);
  if (i < 0 || j < 0 || i == j || n <= std::max(i, j))
    throw InputError(where(path, line), "fragment pair '" + s + "': expected 0 <= i, j < n and i != j");
}

// The blocks of a gt.log / gt.info: a header line and `rows` rows of `rows` (or 4) numbers.
template <class Block, class Fill>
std::vector<Block> read_blocks(const std::string& path, const char* what, int rows, int cols, Fill fill) {
  const auto lines = text_lines(path, what);
  std::vector<Block> out;
  std::set<std::pair<int, int>> seen;
  int n_scene = -1;
  for (size_t k = 0; k < lines.size();) {
    Block b;
    b.line = lines[k].first;
    block_header(path, b.line, lines[k].second, b.i, b.j, b.n);
    if (n_scene >= 0 && b.n != n_scene)
      throw InputError(where(path, b.line), "n = " + std::to_string(b.n) + " differs from the first block's " +
                                                std::to_string(n_scene) + " (fragments of the scene)");
    n_scene = b.n;
    if (!seen.insert({b.i, b.j}).second)
      throw InputError(where(path, b.line),
                       "pair " + std::to_string(b.i) + " " + std::to_string(b.j) + " listed twice");
    Eigen::MatrixXd m(rows, cols);
    for (int r = 0; r < rows; ++r) {
      const size_t at = k + 1 + static_cast<size_t>(r);
      if (at >= lines.size())
        throw InputError(where(path, b.line), std::string("block ends after ") + std::to_string(r) + " of " +
                                                  std::to_string(rows) + " matrix rows (file ends)");
      const std::vector<double> v = numbers(lines[at].second);
      if (static_cast<int>(v.size()) != cols || !all_finite(v))
        throw InputError(where(path, lines[at].first), "expected " + std::to_string(cols) +
                                                           " numbers of the matrix row, got '" + lines[at].second +
                                                           "'");
      for (int c = 0; c < cols; ++c) m(r, c) = v[static_cast<size_t>(c)];
    }
    fill(b, m);
    out.push_back(std::move(b));
    k += 1 + static_cast<size_t>(rows);
  }
  if (out.empty()) throw InputError(path, std::string("no pair block in the ") + what);
  return out;
}

std::string fragment_file(const std::string& root, int k) { return root + "/cloud_bin_" + std::to_string(k) + ".ply"; }

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error(path + ": cannot write");
}

}  // namespace

std::vector<FragmentPose> read_gt_log(const std::string& path) {
  return read_blocks<FragmentPose>(path, "3DMatch gt.log", 4, 4, [&](FragmentPose& b, const Eigen::MatrixXd& m) {
    b.T = m;
    const Eigen::Matrix3d R = b.T.topLeftCorner<3, 3>();
    const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    const double last = (b.T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
    if (orth > 1e-4 || R.determinant() <= 0 || last > 1e-9) {
      std::ostringstream os;
      os << "pose of pair " << b.i << " " << b.j << " is not rigid (max |R^T R - I| = " << orth
         << ", det R = " << R.determinant() << ", last row off 0 0 0 1 by " << last << ")";
      throw InputError(where(path, b.line), os.str());
    }
  });
}

std::vector<FragmentInfo> read_gt_info(const std::string& path) {
  return read_blocks<FragmentInfo>(path, "3DMatch gt.info", 6, 6, [&](FragmentInfo& b, const Eigen::MatrixXd& m) {
    b.info = m;
    const double asym = (b.info - b.info.transpose()).cwiseAbs().maxCoeff();
    if (!(b.info(0, 0) > 0) || asym > 1e-6 * b.info.cwiseAbs().maxCoeff())
      throw InputError(where(path, b.line), "information matrix of pair " + std::to_string(b.i) + " " +
                                                std::to_string(b.j) + " is not symmetric with a positive info(0,0)");
  });
}

std::string scene_marker(const FragmentSceneOptions& o) {
  return "fragments=" + std::to_string(o.fragments) + " points=" + std::to_string(o.points) +
         " info=" + std::to_string(o.write_info ? 1 : 0) + " seed=" + std::to_string(o.seed) +
         (o.source == "shapes" ? std::string() : " source=" + o.source) + "\n";
}

const std::vector<ShippedScan>& shipped_scans() {
  // Units: the bunny spans 0.155 x 0.151 x 0.120 (metres: the Stanford bunny
  // is about 15 cm tall); the surface_matching files span 230-300 units per
  // axis with z near -600 (millimetres: the range scans of the PPF paper's
  // objects, a 26 cm parasaurolophus model).
  static const std::vector<ShippedScan> t{{"bunny", "viz/data/bunny.ply", "opencv-doc", "m", 1.0},
                                          {"parasaurolophus", "surface_matching/data/parasaurolophus_6700.ply",
                                           "opencv-doc", "mm", 1e-3},
                                          {"parasaurolophus-28k",
                                           "surface_matching/data/parasaurolophus_low_normals2.ply", "opencv-doc", "mm",
                                           1e-3},
                                          {"rs1", "surface_matching/data/rs1_normals.ply", "opencv-doc", "mm", 1e-3},
                                          {"rs22", "surface_matching/data/rs22_proc2.ply", "opencv-doc", "mm", 1e-3}};
  return t;
}

const ShippedScan* find_shipped_scan(const std::string& name) {
  for (const auto& s : shipped_scans())
    if (name == s.name) return &s;
  return nullptr;
}

std::string shipped_scan_path(const ShippedScan& s) { return opencv_doc_dir() + "/" + s.file; }

void check_scene_source(const std::string& source, const std::string& where_) {
  if (source == "shapes") return;
  const ShippedScan* s = find_shipped_scan(source);
  if (!s) {
    std::string names = "shapes";
    for (const auto& x : shipped_scans()) names += std::string(", ") + x.name;
    throw InputError(where_, "unknown scene source '" + source + "' (" + names + ")");
  }
  const std::string p = shipped_scan_path(*s);
  if (!fs::is_regular_file(p))
    throw InputError(p, std::string("scan '") + s->name + "' not found (install Debian's " + s->package + ")");
}

std::string scene_origin(const FragmentSceneOptions& o) {
  if (o.source == "shapes") return "featbench's shapes3d scene (metres), cut into discs";
  const ShippedScan* s = find_shipped_scan(o.source);
  if (!s) precondition_failed("scene_origin: unknown source '" + o.source + "'");
  std::ostringstream os;
  os << s->package << " " << s->file << " (" << s->unit;
  if (s->to_metres != 1.0) os << ", scaled by " << s->to_metres << " to metres";
  os << "), recentred, at most " << o.points << " points, cut into slabs along its first principal axis";
  return os.str();
}

namespace {

// The scene's points (metres) and, per fragment, the indices of the points it keeps.
void cut_scene(const FragmentSceneOptions& o, std::vector<Eigen::Vector3f>& world,
               std::vector<std::vector<int>>& members) {
  const int n = o.fragments;
  members.assign(static_cast<size_t>(n), {});
  if (o.source == "shapes") {
    world = synthetic_shape(Shape3D::Scene, o.points, o.seed).points;
    constexpr double kRadius = 0.75;
    for (int k = 0; k < n; ++k) {
      const double cx = -0.25 + 0.5 * static_cast<double>(k) / (n - 1);
      for (size_t p = 0; p < world.size(); ++p) {
        const double dx = world[p].x() - cx, dy = world[p].y();
        if (dx * dx + dy * dy < kRadius * kRadius) members[static_cast<size_t>(k)].push_back(static_cast<int>(p));
      }
    }
    return;
  }
  check_scene_source(o.source, "source");
  const ShippedScan& scan = *find_shipped_scan(o.source);
  size_t dropped = 0;
  const Cloud c = load_cloud_file(shipped_scan_path(scan), &dropped);
  std::vector<int> idx(c.size());
  for (size_t k = 0; k < idx.size(); ++k) idx[k] = static_cast<int>(k);
  if (static_cast<int>(idx.size()) > o.points) {
    std::mt19937_64 rng(mix_seed(o.seed, "fragments-3dmatch:decimate"));
    std::shuffle(idx.begin(), idx.end(), rng);
    idx.resize(static_cast<size_t>(o.points));
    std::sort(idx.begin(), idx.end());
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int k : idx) mean += c.points[static_cast<size_t>(k)].cast<double>() * scan.to_metres;
  mean /= static_cast<double>(std::max<size_t>(1, idx.size()));
  std::vector<Eigen::Vector3d> pts;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int k : idx) {
    pts.push_back(c.points[static_cast<size_t>(k)].cast<double>() * scan.to_metres - mean);
    cov += pts.back() * pts.back().transpose();
  }
  const Eigen::Vector3d axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(2);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : pts) {
    lo = std::min(lo, p.dot(axis));
    hi = std::max(hi, p.dot(axis));
  }
  world.clear();
  for (const auto& p : pts) world.push_back(p.cast<float>());
  const double len = hi - lo, width = 0.7 * len;
  for (int k = 0; k < n; ++k) {
    const double a = lo + 0.3 * len * static_cast<double>(k) / (n - 1);
    for (size_t p = 0; p < pts.size(); ++p) {
      const double s = pts[p].dot(axis);
      if (s >= a && s <= a + width) members[static_cast<size_t>(k)].push_back(static_cast<int>(p));
    }
  }
}

}  // namespace

void write_3dmatch_scene(const std::string& dir, const FragmentSceneOptions& o) {
  if (o.fragments < 2) precondition_failed("write_3dmatch_scene: fewer than 2 fragments");
  std::vector<Eigen::Vector3f> world;
  std::vector<std::vector<int>> members;  // world point indices per fragment
  cut_scene(o, world, members);
  std::mt19937_64 rng(mix_seed(o.seed, "fragments-3dmatch:poses"));
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const int n = o.fragments;
  std::vector<Eigen::Matrix4d> pose(static_cast<size_t>(n));  // fragment frame -> world
  for (int k = 0; k < n; ++k) {
    // One draw per statement (argument evaluation order is unspecified).
    Eigen::Vector3d axis, shift;
    for (int c = 0; c < 3; ++c) axis[c] = U(rng);
    for (int c = 0; c < 3; ++c) shift[c] = U(rng);
    const double angle = kPi * (0.5 + 0.5 * U(rng));
    Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
    P.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    P.topRightCorner<3, 1>() = shift;
    pose[static_cast<size_t>(k)] = P;
  }
  // Unique per process and call: two tasks of one run (they run side by
  // side) or two processes may write the same scene at once; the first
  // rename wins and the others find it there.
  static std::atomic<unsigned> calls{0};
  const std::string tmp = dir + ".partial." + std::to_string(::getpid()) + "." + std::to_string(calls++);
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  std::vector<std::vector<Eigen::Vector3d>> local(static_cast<size_t>(n));  // fragment points in their frames
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix4d inv = pose[static_cast<size_t>(k)].inverse();
    Cloud c;
    for (int p : members[static_cast<size_t>(k)]) {
      const Eigen::Vector3d x = (inv * world[static_cast<size_t>(p)].cast<double>().homogeneous()).head<3>();
      local[static_cast<size_t>(k)].push_back(x);
      c.points.push_back(x.cast<float>());
    }
    write_ply(fragment_file(tmp, k), c);  // no normals: 3DMatch's fragments have none
  }
  std::ostringstream log, info;
  log.precision(12);
  info.precision(12);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const auto& mi = members[static_cast<size_t>(i)];
      const auto& mj = members[static_cast<size_t>(j)];
      std::vector<Eigen::Vector3d> shared;  // in fragment j's frame
      for (size_t a = 0; a < mj.size(); ++a)
        if (std::binary_search(mi.begin(), mi.end(), mj[a])) shared.push_back(local[static_cast<size_t>(j)][a]);
      if (j - i > 2) continue;  // the pairs gt.log lists (their shared points: at least 40% of fragment j, tested)
      const Eigen::Matrix4d T = pose[static_cast<size_t>(i)].inverse() * pose[static_cast<size_t>(j)];
      log << i << "\t" << j << "\t" << n << "\n";
      for (int r = 0; r < 4; ++r)
        log << T(r, 0) << " " << T(r, 1) << " " << T(r, 2) << " " << (r == 3 ? 1.0 : T(r, 3)) << "\n";
      const Matrix6d I = registration_information(shared);
      info << i << "\t" << j << "\t" << n << "\n";
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) info << I(r, c) << (c == 5 ? "\n" : " ");
    }
  write_text(tmp + "/gt.log", log.str());
  if (o.write_info) write_text(tmp + "/gt.info", info.str());
  write_text(tmp + "/" + kSceneMarker, scene_marker(o));
  std::error_code ec;
  fs::rename(tmp, dir, ec);
  if (ec) {  // another process wrote the same scene first (same options, same bytes), or dir exists
    fs::remove_all(tmp);
    if (!fs::exists(dir + "/gt.log")) throw std::runtime_error(dir + ": cannot write the fragment scene");
  }
}

namespace {

struct FragmentsOptions {
  std::string root;
  bool generate = false;
  int fragments = 4;
  int points = 20000;
  bool info = true;
  std::string source = "shapes";
};

const ParamBinding<FragmentsOptions>& fragments_params() {
  using O = FragmentsOptions;
  static const auto b =
      ParamBinding<O>()
          .text("root", &O::root,
                "a 3DMatch scene folder: cloud_bin_<k>.ply, gt.log, optional gt.info (relative: to the suite "
                "file's folder); with generate and no root, a folder under the system's temporary directory")
          .flag("generate", &O::generate,
                "write featbench's own scene (synthetic 'scene' shape cut into fragments, exact poses) to root "
                "first, then read it like any scene")
          .integer("fragments", &O::fragments, 2, 64, "generate: fragments cut")
          .integer("points", &O::points, 1000, 2000000, "generate: points of the whole scene")
          .flag("info", &O::info, "generate: write gt.info too")
          .text("source", &O::source,
                "generate: cut from 'shapes' (the synthetic scene) or a real scan Debian ships: bunny, "
                "parasaurolophus, parasaurolophus-28k, rs1, rs22 (opencv-doc; scaled to metres)");
  return b;
}

class Fragments3DMatch final : public CloudDataset {
 public:
  explicit Fragments3DMatch(FragmentsOptions o) : o_(std::move(o)) {}
  bool has_item_pairs() const override { return true; }
  size_t count() const override {
    if (o_.generate) return static_cast<size_t>(o_.fragments);
    try {
      return fragments(o_.root).size();
    } catch (const std::exception&) {
      return 0;  // check() reports it
    }
  }
  size_t item_pair_count() const override {
    if (o_.generate) return static_cast<size_t>(2 * o_.fragments - 3);  // j - i <= 2 (write_3dmatch_scene)
    try {
      return read_gt_log(o_.root + "/gt.log").size();
    } catch (const std::exception&) {
      return 0;  // check() reports it
    }
  }
  Footprint footprint() const override {
    Footprint f;
    f.cloud_points = o_.generate ? o_.points : 500000;  // 3DMatch fragments: a few 100k points
    f.bytes = static_cast<double>(count()) * f.cloud_points * 12;
    return f;
  }
  void check() const override {
    if (o_.generate) return check_scene_source(o_.source, "source");  // written by load()
    for (int k : fragments(o_.root)) {
      const std::string f = fragment_file(o_.root, k);
      if (!fs::is_regular_file(f)) throw InputError(f, "fragment named by " + o_.root + "/gt.log not found");
      check_cloud_file(f);
    }
    item_pairs(0);
  }
  std::vector<CloudItem> load(std::uint64_t seed) const override {
    const std::string root = scene_root(seed);
    std::vector<CloudItem> out;
    for (int k : fragments(root)) {
      CloudItem it;
      it.id = "cloud_bin_" + std::to_string(k);
      it.path = fragment_file(root, k);
      if (!fs::is_regular_file(it.path)) throw InputError(it.path, "fragment named by " + root + "/gt.log not found");
      it.cloud = load_cloud_file(it.path, &it.dropped);
      it.mesh_resolution = mesh_resolution(it.cloud);
      out.push_back(std::move(it));
    }
    note_input_root("fragments-3dmatch", root);
    note_input_file(root + "/gt.log");
    if (fs::exists(root + "/gt.info")) note_input_file(root + "/gt.info");
    return out;
  }
  std::vector<CloudItemPair> item_pairs(std::uint64_t seed) const override {
    const std::string root = scene_root(seed);
    const std::vector<FragmentPose> poses = read_gt_log(root + "/gt.log");
    std::map<std::pair<int, int>, const FragmentInfo*> by_pair;
    std::vector<FragmentInfo> infos;
    const std::string info_path = root + "/gt.info";
    if (fs::exists(info_path)) {
      infos = read_gt_info(info_path);
      for (const auto& f : infos) by_pair[{f.i, f.j}] = &f;
    }
    std::vector<int> frags = fragments(root);
    auto item_of = [&](int k) {
      return static_cast<int>(std::lower_bound(frags.begin(), frags.end(), k) - frags.begin());
    };
    std::vector<CloudItemPair> out;
    const std::string scene = fs::path(root).filename().string();
    for (const auto& p : poses) {
      CloudItemPair q;
      q.target_index = p.i;
      q.source_index = p.j;
      q.fragments = p.n;
      q.target = item_of(p.i);
      q.source = item_of(p.j);
      q.T = p.T;
      q.scene = scene;
      if (!infos.empty()) {
        const auto it = by_pair.find({p.i, p.j});
        if (it == by_pair.end())
          throw InputError(info_path, "has no block for pair " + std::to_string(p.i) + " " + std::to_string(p.j) +
                                          " of " + where(root + "/gt.log", p.line));
        q.has_info = true;
        q.info = it->second->info;
      }
      out.push_back(q);
    }
    return out;
  }

 private:
  std::string scene_root(std::uint64_t seed) const {
    if (!o_.generate) return o_.root;  // (check() skips generated scenes: seed 0 is never asked for one)
    std::string root = o_.root;
    if (root.empty()) {
      char name[96];
      std::snprintf(name, sizeof name, "featbench-fragments-%016llx",
                    static_cast<unsigned long long>(
                        mix_seed(seed, "fragments:" + std::to_string(o_.fragments) + ":" + std::to_string(o_.points) +
                                           (o_.info ? ":info" : "") + (o_.source == "shapes" ? "" : ":" + o_.source))));
      root = (fs::temp_directory_path() / name).string();
    }
    const FragmentSceneOptions w = scene_options(seed);
    const std::string marker = root + "/" + kSceneMarker;
    {
      static std::mutex mu;  // tasks side by side in one run: one writes, the others wait and read it
      std::lock_guard<std::mutex> lock(mu);
      if (!fs::exists(root)) write_3dmatch_scene(root, w);
    }
    std::ifstream in(marker);
    const std::string have((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (have != scene_marker(w))
      throw InputError(root, have.empty()
                                 ? "exists and is not a scene featbench wrote (no " + std::string(kSceneMarker) +
                                       "): generate does not overwrite it; name another root"
                                 : "holds a scene featbench wrote with other options or seed (" +
                                       have.substr(0, have.find('\n')) + "): remove it or name another root");
    return root;
  }
  FragmentSceneOptions scene_options(std::uint64_t seed) const {
    FragmentSceneOptions w;
    w.fragments = o_.fragments;
    w.points = o_.points;
    w.write_info = o_.info;
    w.seed = seed;
    w.source = o_.source;
    return w;
  }
  // The fragment indices gt.log names, sorted.
  std::vector<int> fragments(const std::string& root) const {
    std::set<int> s;
    for (const auto& p : read_gt_log(root + "/gt.log")) {
      s.insert(p.i);
      s.insert(p.j);
    }
    return {s.begin(), s.end()};
  }

  FragmentsOptions o_;
};

}  // namespace

std::string fragments_scene_origin(const ParamSet& p) {
  const FragmentsOptions o = fragments_params().decode(p);
  if (!o.generate) return "";
  FragmentSceneOptions w;
  w.points = o.points;
  w.source = o.source;
  return scene_origin(w);
}

void register_fragment_datasets(Registry& r) {
  ComponentInfo i;
  i.name = "fragments-3dmatch";
  i.doc = "3DMatch scene layout from disk (cloud_bin_<k>.ply, gt.log poses, optional gt.info), pairs from gt.log; "
          "or featbench's own scene written in that layout (generate)";
  i.origin = "native";
  i.params = fragments_params().schema();
  i.extra["paths_relative_to_suite"] = {"root"};
  i.extra["required_params"] = {"root"};  // unless generate (then optional)
  i.check = [](const ParamSet& p, const std::string& path) {
    if (p.get_string("root").empty() && !p.get_bool("generate"))
      throw InputError(path + ".root", "no scene folder given (or set generate)");
    if (p.get_bool("generate")) check_scene_source(p.get_string("source"), path + ".source");
  };
  r.add<CloudDataset>(i, [](const ParamSet& p) {
    return std::make_unique<Fragments3DMatch>(fragments_params().decode(p));
  });
}

}  // namespace fb
