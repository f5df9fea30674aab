#include "clothsense/tracking/mesh_correspondence.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/tracking/tracking_mesh.hpp"

namespace clothsense::tracking {

cv::Mat triangle_id_image(const Eigen::Matrix3Xd& V, const std::vector<std::array<int, 3>>& faces,
                          const core::Camera& camera) {
  cv::Mat ids(camera.height, camera.width, CV_32S, cv::Scalar(-1));
  for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
    cv::Point pts[3];
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d v = V.col(faces[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)]);
      if (!(v.z() > 0)) ok = false;
      const Eigen::Vector2d px = ok ? camera.project(v) : Eigen::Vector2d::Zero();
      // fixed point with 4 fractional bits for sub-pixel rasterisation
      pts[k] = cv::Point(static_cast<int>(std::lround(px.x() * 16)), static_cast<int>(std::lround(px.y() * 16)));
    }
    if (ok) cv::fillConvexPoly(ids, pts, 3, cv::Scalar(f), cv::LINE_8, 4);
  }
  return ids;
}

std::vector<Correspondence> correspondences_from_points(const std::vector<cv::Point2f>& previous,
                                                        const std::vector<cv::Point2f>& current, const cv::Mat& ids,
                                                        const Eigen::Matrix3Xd& V_prev,
                                                        const std::vector<std::array<int, 3>>& faces,
                                                        const core::Camera& camera, const cv::Mat& depth_m,
                                                        const cv::Mat& mask) {
  if (previous.size() != current.size())
    throw Error("correspondences_from_points", "previous and current point lists differ in length");
  std::vector<Correspondence> out;
  out.reserve(previous.size());
  for (std::size_t k = 0; k < previous.size(); ++k) {
    const cv::Point2f p = previous[k], q = current[k];
    const int px = static_cast<int>(std::lround(p.x)), py = static_cast<int>(std::lround(p.y));
    const int qx = static_cast<int>(std::lround(q.x)), qy = static_cast<int>(std::lround(q.y));
    if (px < 0 || py < 0 || px >= ids.cols || py >= ids.rows) continue;
    if (qx < 0 || qy < 0 || qx >= depth_m.cols || qy >= depth_m.rows) continue;
    if (ids.at<int>(py, px) < 0) continue;
    if (!mask.empty() && !mask.at<uchar>(qy, qx)) continue;
    const float z = depth_m.at<float>(qy, qx);
    if (!(z > 0)) continue;
    // The triangle containing the point: the rasterised id of its pixel, or a neighbour's when the pixel centre
    // lies in one triangle and the sub-pixel point just across the edge (the one whose smallest barycentric
    // coordinate is largest).
    std::optional<Eigen::Vector3d> beta;
    int f = -1;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = px + dx, y = py + dy;
        if (x < 0 || y < 0 || x >= ids.cols || y >= ids.rows) continue;
        const int g = ids.at<int>(y, x);
        if (g < 0 || g == f) continue;
        const auto& t = faces[static_cast<std::size_t>(g)];
        const auto bg = barycentric(Eigen::Vector2d(p.x, p.y), camera.project(V_prev.col(t[0])),  // [Diss Eq. 5.11]
                                    camera.project(V_prev.col(t[1])), camera.project(V_prev.col(t[2])));
        if (bg && (!beta || bg->minCoeff() > beta->minCoeff())) {
          beta = bg;
          f = g;
        }
      }
    if (!beta) continue;
    Correspondence corr;
    corr.triangle = faces[static_cast<std::size_t>(f)];
    corr.beta = beta->cwiseMax(0.0).cwiseMin(1.0);  // a point just outside the mesh: onto its nearest triangle
    corr.beta /= corr.beta.sum();
    corr.target_m = camera.back_project(q.x, q.y, z);
    out.push_back(corr);
  }
  return out;
}

}  // namespace clothsense::tracking
