#include "clothsense/isolation/pile_analysis_json.hpp"

namespace clothsense::isolation {

namespace {
using nlohmann::json;
json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
const char* support_source_key(SupportSource s) {
  switch (s) {
    case SupportSource::kPose: return "pose";
    case SupportSource::kFitted: return "fitted";
    case SupportSource::kNone: break;
  }
  return "none";
}
json support_json(const PileAnalysis& a) {
  json plane = nullptr;
  if (a.support_plane_camera) {
    const geometry::Plane& p = *a.support_plane_camera;
    plane = {{"normal", vec(p.normal)}, {"offset_m", p.offset}};
  }
  return {{"source", support_source_key(a.support_source)},
          {"plane_camera", plane},
          {"inlier_fraction", a.support_inlier_fraction ? json(*a.support_inlier_fraction) : json(nullptr)}};
}
}  // namespace

json pile_analysis_json(const PileAnalysis& a) {
  const bool stereo_path = !a.disparity.disparity_px.empty();
  json regions = json::array();
  for (const auto& r : a.regions) {
    json o = {{"label", r.region.label},
              {"area_px", r.region.area_px},
              {"area_fraction", r.region.area_px / a.image_px},
              {"bbox", {r.region.bbox.x, r.region.bbox.y, r.region.bbox.width, r.region.bbox.height}},
              {"valid_px", r.valid_px},
              {"mean_depth_m", r.mean_depth_m},
              {"mean_height_m", r.mean_height_m ? json(*r.mean_height_m) : json(nullptr)},
              {"score", r.score},
              {"eligible", r.eligible}};
    if (stereo_path) o["mean_disparity_px"] = r.mean_disparity_px;
    if (r.above_fraction) o["above_fraction"] = *r.above_fraction;
    regions.push_back(o);
  }
  json out = {{"path", stereo_path ? "stereo" : "rgbd"},
              {"image", {{"width", a.segmentation.labels.cols}, {"height", a.segmentation.labels.rows}}},
              {"segmentation",
               {{"segments", a.segmentation.count},
                {"k", a.segmentation.k_used},
                {"processed", {a.segmentation.processed.width, a.segmentation.processed.height}}}},
              {"regions", regions},
              {"largest_region_fraction", a.largest_region_fraction},
              {"top", nullptr},
              {"grasp", nullptr}};
  if (stereo_path)
    out["stereo"] = {{"gain", a.disparity.gain},
                     {"density", a.disparity.density()},
                     {"rejected_by_check_px", a.disparity.rejected_by_check_px}};
  if (const auto* top = a.top_region()) out["top"] = {{"index", *a.top}, {"label", top->region.label}};
  out["no_top"] = a.top ? json(nullptr)
                        : json{{"reason", no_top_reason_key(a.no_top)}, {"message", a.no_top_message}};
  if (!stereo_path) out["support"] = support_json(a);
  if (a.grasp) {
    out["grasp"] = {{"pixel", {a.grasp->pixel.x, a.grasp->pixel.y}},
                    {"clearance_px", a.grasp->clearance_px},
                    {"depth_m", a.grasp->depth_m},
                    {"point_camera_m", vec(a.grasp->point_camera_m)},
                    {"point_world_m", a.grasp->point_world_m ? vec(*a.grasp->point_world_m) : json(nullptr)}};
  }
  return out;
}

}  // namespace clothsense::isolation
