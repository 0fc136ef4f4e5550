#pragma once
// `featbench export-images`: the inputs a suite's feature tasks evaluate,
// built exactly as a run builds them (the same pair builders, seeds and
// transforms), so that a user's own tool can compute features for exactly
// those images and clouds and `features.file` can score them (README:
// Features from files).
//
// Exported: the 2D tasks whose components take keypoints (repeatability2d,
// matching2d) and the 3D ones (repeatability3d, matching3d). Files, relative
// to the output directory, named as the InputSource the components get
// (harness/core/source.hpp):
//   {sequence}/{name}.png            every item image and every second view
//                                    (transformed or real), 8-bit gray: what
//                                    the detectors see
//   {sequence}/H_{item}_to_{name}.txt  the homography mapping the item image
//                                    to the view, x_view ~ H x_item, pixel
//                                    centres at integers; three rows of three
//                                    numbers, as Oxford's H1to3p
//   {sequence}/{name}.ply            every model cloud and transformed scene
//                                    (binary little-endian float x y z)
//   {sequence}/T_{item}_to_{name}.txt  the 4 x 4 rigid motion mapping model
//                                    coordinates to the scene's
//   manifest.json                    every file with its case ids, size and
//                                    SHA-256
#include <string>
#include <vector>

#include "harness/tasks/task.hpp"

namespace fb {

struct ExportedFile {
  std::string path;  // relative to the output directory
  std::string bytes;
};

struct InputExport {
  std::vector<ExportedFile> files;  // in a deterministic order; manifest.json last
  json manifest;
  size_t images = 0, clouds = 0;
  // Inputs that could not be built (a transform failed): "<label>: <file>: <error>".
  std::vector<std::string> failed;
  // Tasks with nothing to export: "<label> (<task>): <reason>".
  std::vector<std::string> skipped;
};

// `suite` is a validated suite's JSON (its "tasks"); `source` names it in
// the manifest. Throws InputError when two inputs would be written under one
// name with different content (naming both), or when an item or input name
// cannot be a file name ("", ".", "..", a '/').
InputExport export_inputs(const json& suite, const std::string& source, const Registry& reg, const RunSettings& s,
                          Progress& progress);

}  // namespace fb
