// The one translation unit with CGAL's AABB tree: ray casting for the
// simulated range scanner (datasets/range_scan.hpp). Simple_cartesian<double>
// needs neither GMP nor -frounding-math; ray/triangle intersection is a
// construction in double precision, which is what a simulated laser needs.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <random>

#include "datasets/range_scan.hpp"
#include "harness/core/parallel.hpp"
#include "harness/core/util.hpp"

namespace fb {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Triangle = K::Triangle_3;
using TriIt = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, TriIt>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

struct Caster {
  std::vector<Triangle> tris;
  Tree tree;
  explicit Caster(const SceneMesh& s) {
    tris.reserve(s.triangles.size());
    for (const auto& t : s.triangles) {
      const auto& a = s.vertices[t[0]];
      const auto& b = s.vertices[t[1]];
      const auto& c = s.vertices[t[2]];
      tris.emplace_back(K::Point_3(a.x(), a.y(), a.z()), K::Point_3(b.x(), b.y(), b.z()),
                        K::Point_3(c.x(), c.y(), c.z()));
    }
    // Degenerate triangles would make the intersection code assert.
    std::vector<Triangle> keep;
    keep.reserve(tris.size());
    index.reserve(tris.size());
    for (size_t i = 0; i < tris.size(); ++i)
      if (!tris[i].is_degenerate()) {
        keep.push_back(tris[i]);
        index.push_back(static_cast<int>(i));
      }
    tris.swap(keep);
    tree.insert(tris.cbegin(), tris.cend());
    tree.build();  // before the concurrent queries
  }
  std::vector<int> index;  // kept triangle -> scene triangle
  // (distance, scene triangle) of the first hit, or (-1, -1).
  std::pair<double, int> cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    if (tris.empty()) return {-1.0, -1};
    const K::Ray_3 ray(K::Point_3(o.x(), o.y(), o.z()), K::Vector_3(d.x(), d.y(), d.z()));
    const auto hit = tree.first_intersection(ray);
    if (!hit) return {-1.0, -1};
    double dist = -1;
    if (const K::Point_3* p = boost::get<K::Point_3>(&hit->first)) {
      dist = std::sqrt(CGAL::squared_distance(ray.source(), *p));
    } else if (const K::Segment_3* sg = boost::get<K::Segment_3>(&hit->first)) {
      dist = std::sqrt(std::min(CGAL::squared_distance(ray.source(), sg->source()),
                                CGAL::squared_distance(ray.source(), sg->target())));
    }
    return {dist, index[static_cast<size_t>(hit->second - tris.cbegin())]};
  }
};

}  // namespace

std::vector<double> cast_rays(const SceneMesh& scene, const std::vector<Eigen::Vector3d>& origins,
                              const std::vector<Eigen::Vector3d>& dirs) {
  const Caster c(scene);
  std::vector<double> out(origins.size());
  for (size_t i = 0; i < origins.size(); ++i) out[i] = c.cast(origins[i], dirs[i].normalized()).first;
  return out;
}

RangeScan simulate_scan(const SceneMesh& scene, const ScannerSpec& spec, std::uint64_t seed) {
  const Caster caster(scene);
  RangeScan s;
  s.lines = spec.lines;
  s.beams = spec.beams;
  s.origin = Eigen::Vector3d(0, 0, spec.height);
  const size_t n = static_cast<size_t>(spec.lines) * spec.beams;
  s.points.assign(n, Eigen::Vector3f::Zero());
  s.hit.assign(n, 0);
  s.range.assign(n, 0.f);
  s.label.assign(n, -1);
  s.instance.assign(n, -1);
  const double deg = M_PI / 180.0;
  fb::parallel_for(0, spec.lines, [&](int l) {
    // One generator per scan line: the result does not depend on threading.
    std::mt19937_64 rng(mix_seed(seed, "scanline:" + std::to_string(l)));
    std::normal_distribution<double> noise(0.0, spec.noise);
    const double phi = 2.0 * M_PI * l / spec.lines;
    for (int b = 0; b < spec.beams; ++b) {
      const double theta = (spec.theta_min + (spec.theta_max - spec.theta_min) *
                                                 (spec.beams == 1 ? 0.5 : double(b) / (spec.beams - 1))) *
                           deg;
      const Eigen::Vector3d d(std::cos(theta) * std::cos(phi), std::cos(theta) * std::sin(phi), std::sin(theta));
      const auto [r0, tri] = caster.cast(s.origin, d);
      const double eps = noise(rng);  // drawn for every beam, hit or not
      if (r0 < 0 || r0 > spec.max_range) continue;
      const double r = std::max(0.0, r0 + (spec.noise > 0 ? eps : 0.0));
      const int i = s.index(l, b);
      s.points[i] = (s.origin + r * d).cast<float>();
      s.hit[i] = 1;
      s.range[i] = static_cast<float>(r);
      s.label[i] = scene.label[tri];
      s.instance[i] = scene.instance[tri];
    }
  });
  return s;
}

}  // namespace fb
