// PLY and PCD loading through PCL's I/O (one of the few translation units
// that include PCL). Normals are read when the file has nx, ny, nz.
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/console/print.h>
#include <pcl/point_types.h>

#include <sys/stat.h>

#include "datasets/cloud3d.hpp"
#include "harness/errors.hpp"

namespace fb {

Cloud load_cloud_file(const std::string& path, size_t* dropped) {
  // PCL prints warnings (unhandled PLY faces) to the console; featbench reports problems itself.
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) throw InputError(path, "point cloud file not found");
  const auto dot = path.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  if (ext == "ply" || ext == "PLY") {
    pcl::PLYReader reader;
    rc = reader.read(path, blob);
  } else if (ext == "pcd" || ext == "PCD") {
    pcl::PCDReader reader;
    rc = reader.read(path, blob);
  } else {
    throw InputError(path, "unknown point cloud format '" + ext + "' (expected .ply or .pcd)");
  }
  if (rc < 0) throw InputError(path, "cannot parse point cloud (truncated or malformed)");
  bool has_x = false, has_n = false;
  for (const auto& f : blob.fields) {
    if (f.name == "x") has_x = true;
    if (f.name == "normal_x") has_n = true;
  }
  if (!has_x) throw InputError(path, "point cloud has no x, y, z fields");
  const size_t expected = static_cast<size_t>(blob.width) * blob.height * blob.point_step;
  if (blob.data.size() < expected) throw InputError(path, "point cloud data is truncated");
  Cloud c;
  if (has_n) {
    pcl::PointCloud<pcl::PointNormal> pc;
    pcl::fromPCLPointCloud2(blob, pc);
    for (const auto& p : pc) {
      c.points.emplace_back(p.x, p.y, p.z);
      c.normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
    }
  } else {
    pcl::PointCloud<pcl::PointXYZ> pc;
    pcl::fromPCLPointCloud2(blob, pc);
    for (const auto& p : pc) c.points.emplace_back(p.x, p.y, p.z);
  }
  if (c.points.empty()) throw InputError(path, "point cloud has no points");
  const size_t d = drop_non_finite(c);
  if (dropped) *dropped = d;
  if (c.points.empty()) throw InputError(path, "every point has a non-finite coordinate");
  return c;
}

}  // namespace fb
