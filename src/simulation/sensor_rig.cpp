// The cell's cameras on a live ClothWorld (see sensor_rig.hpp).

#include "clothsense/simulation/sensor_rig.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <vector>

#include "clothsense/core/error.hpp"

namespace clothsense::simulation {

namespace {

// A w × h rectangle centred at `centre` whose plane normal is `normal`, with local x (size w)
// mapped by the rotation taking +z to `normal`.
core::Mesh rectangle(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double w, double h) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal.normalized()).toRotationMatrix();
  T.translation() = centre;
  return make_plane_mesh(w, h, 1, 1, T);
}

// Mean texture colour over the texels the garment's particles map to (the atlas has unused areas).
cv::Vec3b mean_garment_color(const core::Mesh& mesh, const cv::Mat& texture) {
  if (texture.empty() || mesh.uvs.empty()) return {128, 128, 128};
  double sum[3] = {0, 0, 0};
  for (const auto& uv : mesh.uvs) {
    const int x = std::clamp(static_cast<int>(uv.x() * texture.cols), 0, texture.cols - 1);
    const int y = std::clamp(static_cast<int>(uv.y() * texture.rows), 0, texture.rows - 1);
    const cv::Vec3b c = texture.at<cv::Vec3b>(y, x);
    for (int k = 0; k < 3; ++k) sum[k] += c[k];
  }
  const double n = static_cast<double>(mesh.uvs.size());
  return {cv::saturate_cast<std::uint8_t>(sum[0] / n), cv::saturate_cast<std::uint8_t>(sum[1] / n),
          cv::saturate_cast<std::uint8_t>(sum[2] / n)};
}

// The textured table top of make_table: its texture (sines of every texel) depends only on the size and the
// seed and costs more to draw than a frame's ray cast, so the last few are kept; each scene gets its own copy.
RenderObject table_top(double size_x_m, double size_y_m, std::uint64_t seed) {
  struct Entry {
    double size_x_m, size_y_m;
    std::uint64_t seed;
    RenderObject top;
  };
  constexpr std::size_t kKept = 4;
  static std::mutex mutex;
  static std::vector<Entry> kept;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = std::find_if(kept.begin(), kept.end(), [&](const Entry& e) {
    return e.size_x_m == size_x_m && e.size_y_m == size_y_m && e.seed == seed;
  });
  if (it == kept.end()) {
    if (kept.size() == kKept) kept.erase(kept.begin());
    kept.push_back({size_x_m, size_y_m, seed, make_table(size_x_m, size_y_m, seed)});
    it = kept.end() - 1;
  }
  RenderObject top = it->top;
  top.texture = it->top.texture.clone();
  return top;
}

}  // namespace

std::uint8_t garment_mask_id(int index) {
  if (index < 0 || index > kMaskLastGarment - kMaskFirstGarment)
    throw Error("garment_mask_id", "garment index " + std::to_string(index) + " has no mask id (at most " +
                                       std::to_string(kMaskLastGarment - kMaskFirstGarment + 1) + " garments)");
  return static_cast<std::uint8_t>(kMaskFirstGarment + index);
}

RenderScene scene_from_world(const ClothWorld& world, const WorldSceneOptions& o, const std::vector<HandPose>& hands) {
  RenderScene s;
  s.light = o.light;
  const Table& t = world.table();
  const double w = t.x_max - t.x_min, d = t.y_max - t.y_min, cx = 0.5 * (t.x_min + t.x_max),
               cy = 0.5 * (t.y_min + t.y_max);
  // Table top (z = 0) with its texture; the four sides in the top's mean colour; then the floor.
  RenderObject top = table_top(w, d, o.table_texture_seed);
  for (auto& v : top.mesh.vertices) v += Eigen::Vector3f(static_cast<float>(cx), static_cast<float>(cy), 0.0f);
  const cv::Scalar mean = cv::mean(top.texture);
  s.objects.push_back(top);
  RenderObject side;
  side.kind = SurfaceKind::kTable;
  side.instance_id = kMaskTable;
  side.color = cv::Vec3b(cv::saturate_cast<std::uint8_t>(0.8 * mean[0]), cv::saturate_cast<std::uint8_t>(0.8 * mean[1]),
                         cv::saturate_cast<std::uint8_t>(0.8 * mean[2]));
  const double h = t.height_m;
  side.mesh = rectangle({cx, t.y_min, -h / 2}, -Eigen::Vector3d::UnitY(), w, h);
  s.objects.push_back(side);
  side.mesh = rectangle({cx, t.y_max, -h / 2}, Eigen::Vector3d::UnitY(), w, h);
  s.objects.push_back(side);
  side.mesh = rectangle({t.x_min, cy, -h / 2}, -Eigen::Vector3d::UnitX(), h, d);
  s.objects.push_back(side);
  side.mesh = rectangle({t.x_max, cy, -h / 2}, Eigen::Vector3d::UnitX(), h, d);
  s.objects.push_back(side);
  for (auto& obj : s.objects) obj.mesh.uvs.resize(obj.texture.empty() ? 0 : obj.mesh.vertices.size());
  if (o.floor) {
    RenderObject floor;
    floor.kind = SurfaceKind::kBackground;
    floor.instance_id = kMaskBackground;
    floor.color = o.floor_color;
    floor.mesh = rectangle({cx, cy, -h}, Eigen::Vector3d::UnitZ(), 10.0, 10.0);
    floor.mesh.uvs.clear();
    s.objects.push_back(floor);
  }
  if (o.back_wall) {
    RenderObject wall;
    wall.kind = SurfaceKind::kBackground;
    wall.instance_id = kMaskBackground;
    wall.color = o.back_wall_color;
    wall.mesh = rectangle({cx, o.back_wall_y_m, 1.0}, -Eigen::Vector3d::UnitY(), 10.0, 10.0);
    wall.mesh.uvs.clear();
    s.objects.push_back(wall);
  }
  for (int g = 0; g < world.garment_count(); ++g) {
    RenderObject obj;
    obj.kind = SurfaceKind::kGarment;
    obj.instance_id = garment_mask_id(g);
    obj.mesh = world.garment_mesh(g);
    const cv::Mat& tex = world.garment_texture(g);
    if (o.plain_garments) {
      obj.color = mean_garment_color(obj.mesh, tex);
    } else if (!tex.empty() && obj.mesh.uvs.size() == obj.mesh.vertices.size()) {
      obj.texture = tex;
    }
    s.objects.push_back(std::move(obj));
  }
  for (const HandPose& hp : hands) {
    const auto seg = hp.segment();
    Capsule hand;
    hand.a = seg[0];
    hand.b = seg[1];
    hand.radius_m = hp.radius_m;
    s.capsules.push_back(hand);
    const Eigen::Vector3d dir = hp.T_world_hand.linear().col(0).normalized();
    Capsule forearm;
    forearm.radius_m = o.forearm_radius_m;
    forearm.a = seg[1] + (hp.radius_m + 0.5 * o.forearm_radius_m) * dir;
    forearm.b = forearm.a + o.forearm_length_m * dir;
    forearm.color = cv::Vec3b(110, 140, 195);
    s.capsules.push_back(forearm);
  }
  return s;
}

std::optional<std::string> WorldCameraOptions::validate() const {
  if (auto e = render.validate()) return "render: " + *e;
  if ((truth_outputs & ~kRenderAll) != 0) return "truth_outputs names unknown images: " + std::to_string(truth_outputs);
  if (auto e = kinect.validate()) return "kinect: " + *e;
  if (auto e = stereo.validate()) return "stereo: " + *e;
  if (auto e = side.validate()) return "side: " + *e;
  if (!(overhead_position_m.z() > 0)) return "the overhead sensors must be above the table (z > 0)";
  return std::nullopt;
}

WorldCameras::WorldCameras(WorldCameraOptions options) : options_(std::move(options)), renderer_(options_.render) {
  if (auto e = options_.validate()) throw Error("WorldCameraOptions", *e);
}

Eigen::Isometry3d WorldCameras::overhead_rgbd_pose() const {
  const Eigen::Vector3d& p = options_.overhead_position_m;
  return overhead_pose(p.x(), p.y(), p.z());
}

Eigen::Isometry3d WorldCameras::overhead_left_pose() const {
  const Eigen::Vector3d& p = options_.overhead_position_m;
  return overhead_pose(p.x() - 0.5 * options_.stereo.baseline_m, p.y(), p.z());
}

RgbdCapture WorldCameras::capture_rgbd(const ClothWorld& world, const Eigen::Isometry3d& T_world_camera, core::Rng& rng,
                                       const std::vector<HandPose>& hands) const {
  const RenderScene s = scene_from_world(world, options_.scene, hands);
  RgbdCapture c = simulation::capture_rgbd(renderer_, s, T_world_camera, options_.kinect, rng, options_.truth_outputs);
  c.frame.t_s = world.time_s();
  return c;
}

RgbdCapture WorldCameras::capture_overhead_rgbd(const ClothWorld& world, core::Rng& rng,
                                                const std::vector<HandPose>& hands) const {
  return capture_rgbd(world, overhead_rgbd_pose(), rng, hands);
}

StereoPair WorldCameras::capture_overhead_stereo(const ClothWorld& world, core::Rng& rng) const {
  const RenderScene s = scene_from_world(world, options_.scene);
  return capture_stereo(renderer_, s, overhead_left_pose(), options_.stereo, rng, options_.truth_outputs);
}

OverheadCapture WorldCameras::capture_overhead(const ClothWorld& world, core::Rng& rng,
                                               const std::vector<HandPose>& hands) const {
  const RenderScene s = scene_from_world(world, options_.scene, hands);
  OverheadCapture c;
  c.T_world_rgbd = overhead_rgbd_pose();
  c.T_world_left = overhead_left_pose();
  c.rgbd = simulation::capture_rgbd(renderer_, s, c.T_world_rgbd, options_.kinect, rng, options_.truth_outputs);
  c.rgbd.frame.t_s = world.time_s();
  c.stereo = capture_stereo(renderer_, s, c.T_world_left, options_.stereo, rng, options_.truth_outputs);
  c.height_m = height_image(c.rgbd.truth);
  c.measured_height_m = height_from_depth(c.rgbd.frame.depth_m, c.rgbd.frame.camera, c.T_world_rgbd);
  return c;
}

cv::Mat WorldCameras::overhead_height_image(const ClothWorld& world) const {
  const RenderScene s = scene_from_world(world, options_.scene);
  return height_image(renderer_.render(s, options_.kinect.camera, overhead_rgbd_pose(), kRenderDepth));
}

SideView WorldCameras::capture_side_view(const ClothWorld& world, int garment, double azimuth_rad,
                                         core::Rng& rng) const {
  if (garment < 0 || garment >= world.garment_count())
    throw Error("capture_side_view", "garment " + std::to_string(garment) + " is not in the world (" +
                                         std::to_string(world.garment_count()) + " garments)");
  const auto pos = world.garment_positions(garment);
  Eigen::Vector3f lo = pos.front(), hi = pos.front();
  for (const auto& p : pos) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d centre = (0.5 * (lo + hi)).cast<double>();
  const double extent = (hi - lo).cast<double>().maxCoeff();
  SideCameraOptions so = options_.side;
  if (options_.side_fit_item) {
    // The item's largest extent, with a 20 % margin, must fit into the shorter half-image:
    // distance ≥ 1.2 · (extent / 2) · f / (half image) + extent / 2 (the item's own depth).
    const core::Camera& cam = so.camera;
    const double half_px = 0.5 * std::min(cam.width, cam.height);
    const double need = 1.2 * 0.5 * extent * std::max(cam.fx, cam.fy) / half_px + 0.5 * extent;
    so.distance_m = std::max(so.distance_m, need);
    so.backdrop_behind_m = std::max(so.backdrop_behind_m, 0.5 * extent + 0.2);
  }
  WorldSceneOptions wo = options_.scene;
  wo.floor = false;
  const RenderScene s = scene_from_world(world, wo);
  return simulation::capture_side_view(renderer_, s, centre, azimuth_rad, so, rng);
}

cv::Mat height_from_depth(const cv::Mat& depth_m, const core::Camera& camera, const Eigen::Isometry3d& T_world_camera) {
  if (depth_m.type() != CV_32F) throw Error("height_from_depth", "depth must be CV_32F");
  cv::Mat h(depth_m.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < h.rows; ++y)
    for (int x = 0; x < h.cols; ++x) {
      const float z = depth_m.at<float>(y, x);
      if (z <= 0) continue;
      const Eigen::Vector3d p = T_world_camera * camera.back_project(x, y, z);
      h.at<float>(y, x) = static_cast<float>(std::max(0.0, p.z()));
    }
  return h;
}

SimCamera::SimCamera(const ClothWorld& world, const WorldCameras& cameras, const Eigen::Isometry3d& T_world_camera,
                     std::uint64_t seed)
    : world_(world), cameras_(cameras), T_world_camera_(T_world_camera), rng_(seed) {}

std::optional<core::RgbdFrame> SimCamera::next() {
  RgbdCapture c = cameras_.capture_rgbd(world_, T_world_camera_, rng_, hands_);
  last_mask_ = c.mask;
  return c.frame;
}

}  // namespace clothsense::simulation
