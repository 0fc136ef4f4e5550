// Seeded outdoor scenes, reconstruction of scan polygons and the
// simulated-scans dataset (datasets/range_scan.hpp). Ray casting lives in
// datasets/range_scan_cgal.cpp: without CGAL (FEATBENCH_WITH_CGAL=OFF) the
// dataset is not built; scenes and reconstruction are.
#include "datasets/range_scan.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include "harness/core/build_options.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/options.hpp"
#include "harness/core/util.hpp"
#include "harness/core/registry.hpp"

namespace fb {

const char* scan_class_name(int c) {
  static const char* names[] = {"ground", "tree", "building", "step", "car", "person"};
  return c >= 0 && c < kScanClasses ? names[c] : "unknown";
}
std::vector<std::string> scan_class_names() {
  std::vector<std::string> v;
  for (int c = 0; c < kScanClasses; ++c) v.emplace_back(scan_class_name(c));
  return v;
}

const std::vector<std::string>& labelled_class_vocabulary() {
  static const std::vector<std::string> v = [] {
    std::vector<std::string> out = scan_class_names();
    std::vector<std::string> more = {"vegetation", "roof"};  // CGAL's b9 labels (with ground)
    const auto& s3d = semantic3d_class_names();
    more.insert(more.end(), s3d.begin(), s3d.end());
    // ISPRS 3D semantic labelling (Vaihingen), Niemeyer et al. 2014.
    for (const char* c :
         {"powerline", "low_vegetation", "impervious_surfaces", "car", "fence", "roof", "facade", "shrub", "tree"})
      more.emplace_back(c);
    for (const auto& m : more)
      if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
    return out;
  }();
  return v;
}

size_t ScanPolygons::edge_count() const {
  size_t n = 0;
  for (const auto& a : adjacency) n += a.size();
  return n / 2;
}

namespace {

struct Builder {
  SceneMesh& m;
  int label = 0, inst = 0;
  void tri(int a, int b, int c) {
    m.triangles.push_back({a, b, c});
    m.label.push_back(label);
    m.instance.push_back(inst);
  }
  int v(const Eigen::Vector3d& p) {
    m.vertices.push_back(p);
    return static_cast<int>(m.vertices.size()) - 1;
  }
  // Box of half sizes (hx, hy) centred at (cx, cy), from z0 to z1, rotated by yaw.
  void box(double cx, double cy, double hx, double hy, double z0, double z1, double yaw) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    int id[8];
    for (int k = 0; k < 8; ++k) {
      const double x = (k & 1 ? hx : -hx), y = (k & 2 ? hy : -hy), z = (k & 4 ? z1 : z0);
      id[k] = v({cx + c * x - s * y, cy + s * x + c * y, z});
    }
    const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : f) {
      tri(id[q[0]], id[q[1]], id[q[2]]);
      tri(id[q[0]], id[q[2]], id[q[3]]);
    }
  }
  // Vertical n-gon prism of radius r from z0 to z1 (with caps).
  void prism(double cx, double cy, double r, double z0, double z1, int n = 8) {
    std::vector<int> lo, hi;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      lo.push_back(v({cx + r * std::cos(a), cy + r * std::sin(a), z0}));
      hi.push_back(v({cx + r * std::cos(a), cy + r * std::sin(a), z1}));
    }
    const int cl = v({cx, cy, z0}), ch = v({cx, cy, z1});
    for (int k = 0; k < n; ++k) {
      const int k2 = (k + 1) % n;
      tri(lo[k], lo[k2], hi[k2]);
      tri(lo[k], hi[k2], hi[k]);
      tri(cl, lo[k2], lo[k]);
      tri(ch, hi[k], hi[k2]);
    }
  }
  // Sphere (subdivided octahedron, 128 triangles), radii (r, r, rz).
  void sphere(const Eigen::Vector3d& c, double r, double rz) {
    std::vector<std::array<Eigen::Vector3d, 3>> f;
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        for (int sz : {-1, 1}) {
          std::array<Eigen::Vector3d, 3> t{sx * X, sy * Y, sz * Z};
          if (sx * sy * sz < 0) std::swap(t[1], t[2]);
          f.push_back(t);
        }
    for (int it = 0; it < 2; ++it) {
      std::vector<std::array<Eigen::Vector3d, 3>> g;
      for (const auto& t : f) {
        const Eigen::Vector3d a = (t[0] + t[1]).normalized(), b = (t[1] + t[2]).normalized(),
                              d = (t[2] + t[0]).normalized();
        g.push_back({t[0], a, d});
        g.push_back({a, t[1], b});
        g.push_back({d, b, t[2]});
        g.push_back({a, b, d});
      }
      f.swap(g);
    }
    for (const auto& t : f) {
      int id[3];
      for (int k = 0; k < 3; ++k) id[k] = v(c + Eigen::Vector3d(r * t[k].x(), r * t[k].y(), rz * t[k].z()));
      tri(id[0], id[1], id[2]);
    }
  }
};

struct Terrain {
  double ax, ay, hill, hx, hy, sigma;
  double h(double x, double y) const {
    const double dx = x - hx, dy = y - hy;
    return ax * x + ay * y + hill * std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
  }
};

}  // namespace

SceneMesh make_scene(const SceneSpec& spec, std::uint64_t seed) {
  std::mt19937_64 rng(mix_seed(seed, "scene"));
  auto U = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  SceneMesh m;
  Builder B{m};
  // Ground: a tilted plane (slopes up to ~3 degrees) with a hill, 1 m grid.
  Terrain T{U(-0.05, 0.05), U(-0.05, 0.05), U(0.5, 2.0), 0, 0, U(4, 8)};
  {
    const double a = U(0, 2 * M_PI), r = U(0.5, 0.9) * spec.extent;
    T.hx = r * std::cos(a);
    T.hy = r * std::sin(a);
  }
  const double G = spec.extent + 15;
  const int n = static_cast<int>(std::ceil(2 * G));
  B.label = kGround;
  B.inst = 0;
  const int base = static_cast<int>(m.vertices.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = -G + 2 * G * i / n, y = -G + 2 * G * j / n;
      B.v({x, y, T.h(x, y)});
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = base + j * (n + 1) + i;
      B.tri(a, a + 1, a + n + 2);
      B.tri(a, a + n + 2, a + n + 1);
    }
  // Objects: footprints as circles, placed without overlap.
  struct Circle {
    double x, y, r;
  };
  std::vector<Circle> placed{{0, 0, 2.0}};  // keep the scanner free
  int inst = 0;
  auto place = [&](double radius, double rmin, double* x, double* y) {
    for (int t = 0; t < 400; ++t) {
      const double a = U(0, 2 * M_PI), r = U(rmin, spec.extent);
      const double px = r * std::cos(a), py = r * std::sin(a);
      bool ok = true;
      for (const auto& c : placed) ok = ok && std::hypot(px - c.x, py - c.y) > c.r + radius + 0.8;
      if (ok) {
        placed.push_back({px, py, radius});
        *x = px;
        *y = py;
        return true;
      }
    }
    return false;
  };
  auto ground_min = [&](double x, double y, double r) {
    double z = T.h(x, y);
    for (int k = 0; k < 8; ++k) z = std::min(z, T.h(x + r * std::cos(k * M_PI / 4), y + r * std::sin(k * M_PI / 4)));
    return z - 0.05;
  };
  double x = 0, y = 0;
  for (int i = 0; i < spec.buildings; ++i) {
    const double hx = U(3, 7), hy = U(3, 7);
    if (!place(std::hypot(hx, hy), std::max(8.0, 0.4 * spec.extent), &x, &y)) continue;
    B.label = kBuilding;
    B.inst = ++inst;
    const double z0 = ground_min(x, y, std::hypot(hx, hy));
    // One draw per statement (argument order is unspecified in C++); the
    // order kept is GCC's (last argument first), so its scenes did not change.
    const double yaw = U(0, M_PI);
    const double height = U(4, 12);
    B.box(x, y, hx, hy, z0, z0 + height, yaw);
  }
  for (int i = 0; i < spec.steps; ++i) {
    const int k = 3 + static_cast<int>(U(0, 3));
    const double run = 0.32, rise = U(0.15, 0.2), w = U(1.5, 3), yaw = U(0, 2 * M_PI);
    const double len = k * run;
    if (!place(std::hypot(len / 2, w / 2), 4, &x, &y)) continue;
    B.label = kStep;
    B.inst = ++inst;
    const double z0 = ground_min(x, y, std::hypot(len / 2, w / 2));
    const double c = std::cos(yaw), s = std::sin(yaw);
    for (int j = 0; j < k; ++j) {
      const double off = -len / 2 + (j + 0.5) * run;
      B.box(x + c * off, y + s * off, run / 2, w / 2, z0, z0 + 0.05 + (j + 1) * rise, yaw);
    }
  }
  for (int i = 0; i < spec.cars; ++i) {
    const double L = U(3.8, 4.8), W = U(1.7, 1.9), yaw = U(0, 2 * M_PI);
    if (!place(std::hypot(L / 2, W / 2), 4, &x, &y)) continue;
    B.label = kCar;
    B.inst = ++inst;
    const double z0 = ground_min(x, y, std::hypot(L / 2, W / 2)) + 0.05;
    const double c = std::cos(yaw), s = std::sin(yaw);
    B.box(x, y, L / 2, W / 2, z0 + 0.3, z0 + U(0.95, 1.1), yaw);
    const double cab = U(-0.4, 0.2);
    const double cab_top = U(1.4, 1.55);  // sequenced, in GCC's order (see the buildings)
    const double cab_half = U(0.9, 1.2);
    B.box(x + c * cab, y + s * cab, cab_half, W / 2 - 0.1, z0 + 1.0, z0 + cab_top, yaw);
    for (int wx : {-1, 1})
      for (int wy : {-1, 1}) {
        const double ox = wx * (L / 2 - 0.7), oy = wy * (W / 2 - 0.1);
        B.box(x + c * ox - s * oy, y + s * ox + c * oy, 0.32, 0.12, z0, z0 + 0.62, yaw);
      }
  }
  for (int i = 0; i < spec.trees; ++i) {
    const double R = U(1.2, 2.4);
    if (!place(R, 4, &x, &y)) continue;
    B.label = kTree;
    B.inst = ++inst;
    const double z0 = ground_min(x, y, 0.3), H = U(2.0, 3.5), tr = U(0.12, 0.25);
    B.prism(x, y, tr, z0, z0 + H + 0.5 * R);
    B.sphere({x, y, z0 + H + 0.8 * R}, R, U(0.8, 1.1) * R);
  }
  for (int i = 0; i < spec.persons; ++i) {
    if (!place(0.4, 3, &x, &y)) continue;
    B.label = kPerson;
    B.inst = ++inst;
    const double z0 = ground_min(x, y, 0.25), h = U(1.55, 1.9);
    B.prism(x, y, U(0.15, 0.2), z0, z0 + 0.82 * h, 8);
    B.sphere({x, y, z0 + 0.9 * h}, 0.11, 0.13);
  }
  m.instances = inst + 1;
  return m;
}

ScanPolygons reconstruct(const RangeScan& scan, double max_edge) {
  ScanPolygons P;
  std::vector<int> idx(scan.hit.size(), -1);
  std::vector<int> plabel, pinst;
  for (size_t i = 0; i < scan.hit.size(); ++i)
    if (scan.hit[i]) {
      idx[i] = static_cast<int>(P.points.size());
      P.points.push_back(scan.points[i]);
      plabel.push_back(scan.label[i]);
      pinst.push_back(scan.instance[i]);
    }
  const float me2 = static_cast<float>(max_edge * max_edge);
  auto ok = [&](int a, int b) { return (P.points[a] - P.points[b]).squaredNorm() <= me2; };
  auto vote = [](int a, int b, int c) { return (b == c) ? b : a; };  // majority, else the first
  const Eigen::Vector3f o = scan.origin.cast<float>();
  auto add = [&](int ga, int gb, int gc) {
    const int a = idx[ga], b = idx[gb], c = idx[gc];
    if (a < 0 || b < 0 || c < 0 || !ok(a, b) || !ok(b, c) || !ok(c, a)) return;
    const Eigen::Vector3f ctr = (P.points[a] + P.points[b] + P.points[c]) / 3.f;
    Eigen::Vector3f nrm = (P.points[b] - P.points[a]).cross(P.points[c] - P.points[a]);
    if (!(nrm.norm() > 1e-12f)) return;  // degenerate
    nrm.normalize();
    if (nrm.dot(o - ctr) < 0) nrm = -nrm;
    P.triangles.push_back({a, b, c});
    P.centroid.push_back(ctr);
    P.normal.push_back(nrm);
    P.label.push_back(vote(plabel[a], plabel[b], plabel[c]));
    P.instance.push_back(vote(pinst[a], pinst[b], pinst[c]));
  };
  const int L = scan.lines, Bm = scan.beams;
  for (int l = 0; l < L; ++l) {
    if (l == L - 1 && L < 3) break;
    const int l2 = (l + 1) % L;
    for (int b = 0; b + 1 < Bm; ++b) {
      const int a = scan.index(l, b), bb = scan.index(l2, b), c = scan.index(l, b + 1), d = scan.index(l2, b + 1);
      add(a, bb, c);
      add(bb, d, c);
    }
  }
  P.adjacency.assign(P.triangles.size(), {});
  std::unordered_map<std::uint64_t, int> first;
  first.reserve(P.triangles.size() * 2);
  for (size_t t = 0; t < P.triangles.size(); ++t)
    for (int e = 0; e < 3; ++e) {
      std::uint32_t u = P.triangles[t][e], w = P.triangles[t][(e + 1) % 3];
      if (u > w) std::swap(u, w);
      const std::uint64_t key = (std::uint64_t(u) << 32) | w;
      auto [it, inserted] = first.emplace(key, static_cast<int>(t));
      if (!inserted) {
        P.adjacency[t].push_back(it->second);
        P.adjacency[it->second].push_back(static_cast<int>(t));
      }
    }
  for (auto& a : P.adjacency) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  return P;
}

#if FB_BUILT(CGAL)
namespace {

class SimulatedScans final : public ScanDataset {
 public:
  SceneSpec scene;
  ScannerSpec scanner;
  int train = 2, test = 2;
  double max_edge = 1.5;

  // At most 2 (lines - 1) (beams - 1) polygons a scene; about 200 bytes each
  // with adjacency, features and labels.
  Footprint footprint() const override {
    Footprint f;
    f.polygons = 2.0 * (scanner.lines - 1) * (scanner.beams - 1) * (train + test);
    f.bytes = f.polygons * 200;
    return f;
  }

  ScanSplit load(std::uint64_t seed) const override {
    ScanSplit s;
    auto make = [&](const std::string& id) {
      ScanScene sc;
      sc.id = id;
      sc.seed = mix_seed(seed, "scene:" + id);
      const SceneMesh mesh = make_scene(scene, sc.seed);
      sc.polygons = reconstruct(simulate_scan(mesh, scanner, mix_seed(sc.seed, "scan")), max_edge);
      return sc;
    };
    for (int i = 0; i < train; ++i) s.train.push_back(make("train-" + std::to_string(i)));
    for (int i = 0; i < test; ++i) s.test.push_back(make("test-" + std::to_string(i)));
    return s;
  }
};

struct SimulatedScansOptions {
  enum class Size { Tiny, Small, Medium, Large };
  Size size = Size::Small;
  int train_scenes = 2;
  int test_scenes = 2;
  double noise = 0.01;
  double max_range = 40.0;
  double max_edge = 1.5;
};

const ParamBinding<SimulatedScansOptions>& simulated_scans_params() {
  using O = SimulatedScansOptions;
  using S = O::Size;
  static const auto b =
      ParamBinding<O>()
          .choice("size", &O::size,
                  EnumTable<S>{{"tiny", S::Tiny}, {"small", S::Small}, {"medium", S::Medium}, {"large", S::Large}},
                  "scan lines x beams and scene extent: tiny 240x40 (14 m; ~11k polygons a scene), small 360x64 (24 "
                  "m), "
                  "medium 900x160 (30 m), large 1800x320 (32 m); at most 2 lines (beams - 1) polygons")
          .integer("train_scenes", &O::train_scenes, 1, 50, "training scenes (seeds train-0, train-1, ...)")
          .integer("test_scenes", &O::test_scenes, 1, 50, "test scenes (seeds test-0, ...), never used for training")
          .number("noise", &O::noise, 0.0, 1.0, "range noise sigma (m)")
          .number("max_range", &O::max_range, 1.0, 1000.0, "maximum range (m)")
          .number("max_edge", &O::max_edge, 0.01, 100.0, "longest polygon edge joined by the reconstruction (m)");
  return b;
}

}  // namespace

void register_scan_datasets(Registry& r) {
  ComponentInfo i;
  i.name = "simulated-scans";
  i.doc = "seeded outdoor scenes (ground, buildings, steps, cars, trees, persons) scanned by a rotating 2D laser "
          "(CGAL AABB ray casting), reconstructed into labelled polygons; train/test split by scene seed";
  i.origin = "native";
  i.params = simulated_scans_params().schema();
  r.add<ScanDataset>(i, [](const ParamSet& p) {
    using S = SimulatedScansOptions::Size;
    const SimulatedScansOptions o = simulated_scans_params().decode(p);
    auto d = std::make_unique<SimulatedScans>();
    if (o.size == S::Tiny) {
      d->scanner.lines = 240;
      d->scanner.beams = 40;
      d->scanner.theta_min = -35;
      d->scanner.theta_max = 35;
      d->scene = SceneSpec{2, 2, 3, 3, 4, 14};
    } else if (o.size == S::Small) {
      d->scanner.lines = 360;
      d->scanner.beams = 64;
      d->scene.extent = 24;
    } else if (o.size == S::Medium) {
      d->scanner.lines = 900;
      d->scanner.beams = 160;
      d->scene = SceneSpec{4, 2, 5, 8, 6, 30};
    } else {
      d->scanner.lines = 1800;
      d->scanner.beams = 320;
      d->scene = SceneSpec{5, 3, 7, 10, 8, 32};
    }
    d->train = o.train_scenes;
    d->test = o.test_scenes;
    d->scanner.noise = o.noise;
    d->scanner.max_range = o.max_range;
    d->max_edge = o.max_edge;
    return d;
  });
}

#endif  // FB_BUILT(CGAL)

}  // namespace fb
