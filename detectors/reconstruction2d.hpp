#pragma once
// 2-D reconstruction from an edge map (Bellaire, Talmi, Oezguer, Koschan,
// "Object recognition: obtaining 2-D reconstructions from color edges", IEEE
// SSIAI 1998, section III): edge linking into chains, polygonal approximation,
// straight/curved distinction by fitting circles to neighbouring segments, and
// corner refinement by gradient maximum search.
//
//  1. Linking: 8-connected tracing of the thin edge map (from end points,
//     then junctions, then closed loops), preferring 4-neighbours; chains
//     shorter than `min_chain` pixels are dropped. Chains hold the detector's
//     subpixel points.
//  2. Polygonal approximation: Douglas-Peucker with tolerance `epsilon` px
//     (the seed subdivides by a symmetry test of the lengths a, b of its
//     Fig. 4; Douglas-Peucker is the standard equivalent and is a deviation).
//  3. Straight/curved: two neighbouring segments are combined into one arc when
//     the least-squares circle (Kasa fit) through their chain points passes
//     the seed's four-point test: the start, the two middle points and the end
//     lie at distances d_k from the centre with |d_k - r| <= tau, tau =
//     min(max_tau, kappa r) the dynamic threshold (it grows with the circle;
//     Etemadi fixes 1.4 px; the seed's exact formula, "depending on the square
//     of these distances", is not given, so this form is ours), the centre lies
//     on the same side of both segments (no change of curvature direction),
//     the turn between them is below `max_turn_deg`, both span at least
//     `min_segment` points, and the arc's sagitta over its chord is at least
//     `min_sagitta` px (a circle of huge radius is a straight line). Segments
//     combined with a neighbour are curved, the others straight.
//  4. Corners: vertices between two straight segments turning by at least
//     `corner_deg`. Each is moved to maximise the energy
//       E(v) = G(a, v) + G(v, b) + K / (1 + |v - v0|),
//     G the mean gradient along the line (sampled every 0.5 px, bilinear;
//     the seed uses Bresenham lines) from the neighbouring vertex a to v and
//     from v to b, searched in the 8-neighbourhood (seed), then with steps of
//     0.5 and 0.25 px (a subpixel extension).
#include <opencv2/core.hpp>

#include <vector>

#include "detectors/edge2d.hpp"

namespace fb {

struct ReconstructionOptions {
  int min_chain = 10;        // px
  double epsilon = 1.0;      // Douglas-Peucker tolerance (px)
  double kappa = 0.05;       // dynamic threshold tau = min(max_tau, kappa r) (px)
  double max_tau = 1.0;      // px
  int min_segment = 4;       // points of each segment combined into an arc
  double max_turn_deg = 40;  // segments turning more are never one arc
  double min_sagitta = 0.6;  // px
  double corner_deg = 25;    // minimum turn of a corner between straight segments
  double energy_k = 0.5;     // K of the energy (gray levels per px)
  int max_steps = 20;        // hill-climbing steps per step size
};

struct ReconSegment {
  int chain = 0, first = 0, last = 0;  // point indices into the chain (inclusive)
  bool curved = false;
};

struct ReconCorner {
  cv::Point2d initial, refined;
};

struct Reconstruction {
  std::vector<std::vector<cv::Point2f>> chains;
  std::vector<char> closed;
  std::vector<ReconSegment> segments;
  std::vector<ReconCorner> corners;
};

Reconstruction reconstruct(const EdgeMap& edges, const ReconstructionOptions& o = {});

// Least-squares circle (Kasa): centre and radius; false when degenerate.
bool fit_circle(const std::vector<cv::Point2f>& pts, cv::Point2d& centre, double& radius);

}  // namespace fb
