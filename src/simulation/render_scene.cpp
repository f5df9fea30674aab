// Ray-cast renderer of the simulated world on Embree 3 (see render_scene.hpp).

#include "clothsense/simulation/render_scene.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::simulation {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string embree_error_text(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "unknown error";
  }
}

// Area-weighted vertex normals (unnormalised face normals summed, then normalised).
std::vector<Eigen::Vector3d> vertex_normals(const core::Mesh& m) {
  std::vector<Eigen::Vector3d> n(m.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& f : m.faces) {
    const Eigen::Vector3d p0 = m.vertices[f[0]].cast<double>(), p1 = m.vertices[f[1]].cast<double>(),
                          p2 = m.vertices[f[2]].cast<double>();
    const Eigen::Vector3d fn = (p1 - p0).cross(p2 - p0);
    for (int k = 0; k < 3; ++k) n[f[k]] += fn;
  }
  for (auto& v : n) {
    const double len = v.norm();
    v = len > 0 ? Eigen::Vector3d(v / len) : Eigen::Vector3d::UnitZ();
  }
  return n;
}

cv::Vec3d sample_bilinear(const cv::Mat& tex, double u, double v) {
  // Texel centres at ((i + 0.5) / W, (j + 0.5) / H); v runs down the image (core::Mesh).
  const double x = std::clamp(u, 0.0, 1.0) * tex.cols - 0.5;
  const double y = std::clamp(v, 0.0, 1.0) * tex.rows - 0.5;
  const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, tex.cols - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, tex.rows - 1);
  const int x1 = std::min(x0 + 1, tex.cols - 1), y1 = std::min(y0 + 1, tex.rows - 1);
  const double ax = std::clamp(x - x0, 0.0, 1.0), ay = std::clamp(y - y0, 0.0, 1.0);
  const cv::Vec3b& c00 = tex.at<cv::Vec3b>(y0, x0);
  const cv::Vec3b& c01 = tex.at<cv::Vec3b>(y0, x1);
  const cv::Vec3b& c10 = tex.at<cv::Vec3b>(y1, x0);
  const cv::Vec3b& c11 = tex.at<cv::Vec3b>(y1, x1);
  cv::Vec3d out;
  for (int c = 0; c < 3; ++c)
    out[c] = (1 - ay) * ((1 - ax) * c00[c] + ax * c01[c]) + ay * ((1 - ax) * c10[c] + ax * c11[c]);
  return out;
}

// Ray (origin o, unit direction d) against a capsule; returns the ray parameter of the first hit in
// front of the origin, or +inf. [Quilez, "capsule intersection"]: solve |(o + t d - a) × ba|² = r² |ba|²
// for the cylinder body, then the sphere of the nearer end for the caps.
double intersect_capsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Capsule& c) {
  const Eigen::Vector3d ba = c.b - c.a, oa = o - c.a;
  const double baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa), rdoa = d.dot(oa), oaoa = oa.dot(oa);
  const double r2 = c.radius_m * c.radius_m;
  const double a = baba - bard * bard;
  if (a > 1e-18 * std::max(baba, 1e-30)) {
    const double b = baba * rdoa - baoa * bard;
    const double cc = baba * oaoa - baoa * baoa - r2 * baba;
    const double h = b * b - a * cc;
    if (h < 0) return kInf;
    const double t = (-b - std::sqrt(h)) / a;
    const double y = baoa + t * bard;
    if (y > 0 && y < baba && t > 0) return t;
  }
  // Caps: the two end spheres, nearest positive hit.
  double best = kInf;
  for (const Eigen::Vector3d* end : {&c.a, &c.b}) {
    const Eigen::Vector3d oc = o - *end;
    const double b = d.dot(oc), cc = oc.dot(oc) - r2, h = b * b - cc;
    if (h < 0) continue;
    const double t = -b - std::sqrt(h);
    if (t > 0) best = std::min(best, t);
  }
  return best;
}

Eigen::Vector3d capsule_normal(const Eigen::Vector3d& p, const Capsule& c) {
  const Eigen::Vector3d ba = c.b - c.a;
  const double baba = ba.dot(ba);
  const double s = baba > 0 ? std::clamp((p - c.a).dot(ba) / baba, 0.0, 1.0) : 0.0;
  const Eigen::Vector3d n = p - (c.a + s * ba);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::UnitZ();
}

}  // namespace

std::optional<std::string> RenderOptions::validate() const {
  if (threads < 1) return "threads must be at least 1, got " + std::to_string(threads);
  return std::nullopt;
}

struct Renderer::Impl {
  RTCDevice device = nullptr;
};

Renderer::Renderer(RenderOptions options) : options_(options), impl_(std::make_unique<Impl>()) {
  if (auto e = options_.validate()) throw Error("RenderOptions", *e);
  const std::string config = "threads=" + std::to_string(options_.threads);
  impl_->device = rtcNewDevice(config.c_str());
  if (!impl_->device) throw Error("renderer", "cannot create the Embree device: " + embree_error_text(rtcGetDeviceError(nullptr)));
}

Renderer::~Renderer() {
  if (impl_ && impl_->device) rtcReleaseDevice(impl_->device);
}

namespace {

void validate_scene(const RenderScene& scene, const core::Camera& camera) {
  if (auto e = camera.validate()) throw Error("render camera", *e);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const RenderObject& o = scene.objects[i];
    const std::string where = "render object " + std::to_string(i);
    o.mesh.validate(where);
    if (!o.texture.empty()) {
      if (o.texture.type() != CV_8UC3) throw Error(where, "texture must be CV_8UC3 (BGR)");
      if (o.mesh.uvs.size() != o.mesh.vertices.size()) throw Error(where, "a texture needs one uv per vertex");
    }
  }
  for (std::size_t k = 0; k < scene.capsules.size(); ++k)
    if (!(scene.capsules[k].radius_m > 0))
      throw Error("render capsule " + std::to_string(k), "radius must be positive");
}

/// The scene's triangle meshes as one committed Embree scene; geometry id = object index.
RTCScene build_embree_scene(RTCDevice device, const RenderScene& scene) {
  RTCScene rtc_scene = rtcNewScene(device);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const core::Mesh& m = scene.objects[i].mesh;
    if (m.faces.empty()) continue;
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), m.vertices.size()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), m.faces.size()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      rtcReleaseScene(rtc_scene);
      throw Error("renderer", "Embree buffer allocation failed: " + embree_error_text(rtcGetDeviceError(device)));
    }
    for (std::size_t v = 0; v < m.vertices.size(); ++v)
      for (int c = 0; c < 3; ++c) vb[3 * v + c] = m.vertices[v][c];
    for (std::size_t f = 0; f < m.faces.size(); ++f)
      for (int c = 0; c < 3; ++c) ib[3 * f + c] = static_cast<unsigned>(m.faces[f][c]);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(rtc_scene, geom, static_cast<unsigned>(i));
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(rtc_scene);
  return rtc_scene;
}

/// Unit vertex normals per object (the mesh's own when it has them), empty when not smoothing.
std::vector<std::vector<Eigen::Vector3d>> object_normals(const RenderScene& scene, bool smooth) {
  std::vector<std::vector<Eigen::Vector3d>> normals(scene.objects.size());
  if (!smooth) return normals;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const core::Mesh& m = scene.objects[i].mesh;
    if (m.normals.size() == m.vertices.size() && !m.normals.empty()) {
      normals[i].resize(m.normals.size());
      for (std::size_t v = 0; v < m.normals.size(); ++v) normals[i][v] = m.normals[v].cast<double>().normalized();
    } else {
      normals[i] = vertex_normals(m);
    }
  }
  return normals;
}

RenderOutput allocate_output(const core::Camera& camera, const Eigen::Isometry3d& T_world_camera) {
  RenderOutput out;
  out.camera = camera;
  out.T_world_camera = T_world_camera;
  const int W = camera.width, H = camera.height;
  out.color.create(H, W, CV_8UC3);
  out.depth_m.create(H, W, CV_32F);
  out.mask.create(H, W, CV_8U);
  out.object.create(H, W, CV_32S);
  out.triangle.create(H, W, CV_32S);
  out.barycentric.create(H, W, CV_32FC2);
  out.normal_camera.create(H, W, CV_32FC3);
  return out;
}

/// The nearest hit along one ray: object index (meshes first, then capsules), triangle, barycentrics (u, v) and the
/// ray parameter t of a direction with unit camera z (t = depth). object < 0: nothing hit.
struct RayHit {
  double t = kInf;
  int object = -1, triangle = -1;
  double u = 0, v = 0;
};

/// Embree's hit on the meshes, refined in double precision (Möller–Trumbore on the hit triangle), so depth and
/// barycentrics are exact to the float vertex positions, not to Embree's float arithmetic.
RayHit intersect_meshes(RTCScene rtc_scene, const RenderScene& scene, const Eigen::Vector3d& origin, const Eigen::Vector3d& d) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(rtc_scene, &ctx, &rh);

  RayHit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.object = static_cast<int>(rh.hit.geomID);
  hit.triangle = static_cast<int>(rh.hit.primID);
  hit.t = rh.ray.tfar;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  const core::Mesh& m = scene.objects[hit.object].mesh;
  const auto& f = m.faces[hit.triangle];
  const Eigen::Vector3d p0 = m.vertices[f[0]].cast<double>(), p1 = m.vertices[f[1]].cast<double>(),
                        p2 = m.vertices[f[2]].cast<double>();
  const Eigen::Vector3d e1 = p1 - p0, e2 = p2 - p0, pv = d.cross(e2);
  const double det = e1.dot(pv);
  if (std::abs(det) > 1e-300) {
    const Eigen::Vector3d tv = origin - p0, qv = tv.cross(e1);
    const double u = tv.dot(pv) / det, v = d.dot(qv) / det, t = e2.dot(qv) / det;
    if (t > 0 && std::abs(t - hit.t) < 1e-3 * std::max(1.0, hit.t)) {
      hit.t = t;
      hit.u = u;
      hit.v = v;
    }
  }
  return hit;
}

/// A capsule nearer than the mesh hit replaces it.
void intersect_capsules(const RenderScene& scene, const Eigen::Vector3d& origin, const Eigen::Vector3d& d, RayHit& hit) {
  const int n_objects = static_cast<int>(scene.objects.size());
  const double d_len = d.norm();
  const Eigen::Vector3d d_unit = d / d_len;
  for (std::size_t k = 0; k < scene.capsules.size(); ++k) {
    const double s = intersect_capsule(origin, d_unit, scene.capsules[k]);
    const double t = s / d_len;  // along the unit-z direction
    if (t < hit.t) {
      hit.t = t;
      hit.object = n_objects + static_cast<int>(k);
      hit.triangle = -1;
      hit.u = hit.v = 0;
    }
  }
}

/// What the surface looks like at a hit: unit normal (not yet facing the camera), albedo (BGR) and instance id.
struct SurfaceSample {
  Eigen::Vector3d n;
  cv::Vec3d albedo;
  std::uint8_t id;
};

SurfaceSample sample_surface(const RenderScene& scene, const std::vector<std::vector<Eigen::Vector3d>>& normals,
                             bool smooth_normals, const RayHit& hit, const Eigen::Vector3d& p) {
  const int n_objects = static_cast<int>(scene.objects.size());
  SurfaceSample s;
  if (hit.object >= n_objects) {
    const Capsule& c = scene.capsules[hit.object - n_objects];
    s.n = capsule_normal(p, c);
    s.albedo = cv::Vec3d(c.color[0], c.color[1], c.color[2]);
    s.id = c.instance_id;
    return s;
  }
  const RenderObject& o = scene.objects[hit.object];
  const core::Mesh& m = o.mesh;
  const auto& f = m.faces[hit.triangle];
  const double w0 = 1 - hit.u - hit.v, w1 = hit.u, w2 = hit.v;
  Eigen::Vector3d& n = s.n;
  if (smooth_normals) {
    n = w0 * normals[hit.object][f[0]] + w1 * normals[hit.object][f[1]] + w2 * normals[hit.object][f[2]];
  } else {
    n = (m.vertices[f[1]] - m.vertices[f[0]]).cast<double>().cross((m.vertices[f[2]] - m.vertices[f[0]]).cast<double>());
  }
  if (n.norm() == 0) n = Eigen::Vector3d::UnitZ();
  n.normalize();
  if (!o.texture.empty()) {
    const Eigen::Vector2d uv =
        w0 * m.uvs[f[0]].cast<double>() + w1 * m.uvs[f[1]].cast<double>() + w2 * m.uvs[f[2]].cast<double>();
    s.albedo = sample_bilinear(o.texture, uv.x(), uv.y());
  } else if (m.colors.size() == m.vertices.size() && !m.colors.empty()) {
    // Vertex colours are RGB; the images are BGR.
    for (int c = 0; c < 3; ++c)
      s.albedo[2 - c] = w0 * m.colors[f[0]][c] + w1 * m.colors[f[1]][c] + w2 * m.colors[f[2]][c];
  } else {
    s.albedo = cv::Vec3d(o.color[0], o.color[1], o.color[2]);
  }
  s.id = o.instance_id;
  return s;
}

void write_background(RenderOutput& out, int x, int y, const cv::Vec3b& sky) {
  out.color.at<cv::Vec3b>(y, x) = sky;
  out.depth_m.at<float>(y, x) = 0.0f;
  out.mask.at<std::uint8_t>(y, x) = kMaskNone;
  out.object.at<int>(y, x) = -1;
  out.triangle.at<int>(y, x) = -1;
  out.barycentric.at<cv::Vec2f>(y, x) = cv::Vec2f(0, 0);
  out.normal_camera.at<cv::Vec3f>(y, x) = cv::Vec3f(0, 0, 0);
}

/// Runs `row(y)` for every row, in contiguous bands of rows per thread (threads never share cache lines).
template <class RowFn>
void for_each_row(int H, int threads, const RowFn& row) {
  const int n_threads = std::max(1, std::min(threads, H));
  if (n_threads == 1) {
    for (int y = 0; y < H; ++y) row(y);
    return;
  }
  std::vector<std::thread> workers;
  for (int t = 0; t < n_threads; ++t)
    workers.emplace_back([&, t]() {
      const int y0 = H * t / n_threads, y1 = H * (t + 1) / n_threads;
      for (int y = y0; y < y1; ++y) row(y);
    });
  for (auto& w : workers) w.join();
}

}  // namespace

RenderOutput Renderer::render(const RenderScene& scene, const core::Camera& camera,
                              const Eigen::Isometry3d& T_world_camera) const {
  validate_scene(scene, camera);
  RTCScene rtc_scene = build_embree_scene(impl_->device, scene);
  const std::vector<std::vector<Eigen::Vector3d>> normals = object_normals(scene, options_.smooth_normals);
  RenderOutput out = allocate_output(camera, T_world_camera);
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d origin = T_world_camera.translation();
  Eigen::Vector3d to_light = scene.light.to_light_world;
  to_light = to_light.norm() > 0 ? Eigen::Vector3d(to_light.normalized()) : Eigen::Vector3d::UnitZ();

  auto shade_row = [&](int y) {
    for (int x = 0; x < camera.width; ++x) {
      // Ray direction with unit z in the camera frame, so the ray parameter t equals the depth z.
      const Eigen::Vector3d d_cam((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1.0);
      const Eigen::Vector3d d = R * d_cam;
      RayHit hit = intersect_meshes(rtc_scene, scene, origin, d);
      intersect_capsules(scene, origin, d, hit);
      if (hit.object < 0) {
        write_background(out, x, y, scene.sky_color);
        continue;
      }
      const Eigen::Vector3d p = origin + hit.t * d;
      SurfaceSample s = sample_surface(scene, normals, options_.smooth_normals, hit, p);
      if (s.n.dot(d) > 0) s.n = -s.n;  // two-sided: the normal faces the camera
      // colour = albedo · (ambient + diffuse · max(0, n·l))
      const double shade = scene.light.ambient + scene.light.diffuse * std::max(0.0, s.n.dot(to_light));
      cv::Vec3b col;
      for (int c = 0; c < 3; ++c) col[c] = cv::saturate_cast<std::uint8_t>(s.albedo[c] * shade);
      const Eigen::Vector3d n_cam = R.transpose() * s.n;
      out.color.at<cv::Vec3b>(y, x) = col;
      out.depth_m.at<float>(y, x) = static_cast<float>(hit.t);
      out.mask.at<std::uint8_t>(y, x) = s.id;
      out.object.at<int>(y, x) = hit.object;
      out.triangle.at<int>(y, x) = hit.triangle;
      out.barycentric.at<cv::Vec2f>(y, x) = cv::Vec2f(static_cast<float>(hit.u), static_cast<float>(hit.v));
      out.normal_camera.at<cv::Vec3f>(y, x) =
          cv::Vec3f(static_cast<float>(n_cam.x()), static_cast<float>(n_cam.y()), static_cast<float>(n_cam.z()));
    }
  };
  for_each_row(camera.height, options_.threads, shade_row);
  rtcReleaseScene(rtc_scene);
  return out;
}

std::optional<Eigen::Vector3d> surface_point_world(const RenderScene& scene, const RenderOutput& out, int x,
                                                   int y) {
  if (x < 0 || y < 0 || x >= out.object.cols || y >= out.object.rows) return std::nullopt;
  const int obj = out.object.at<int>(y, x);
  if (obj < 0) return std::nullopt;
  if (obj < static_cast<int>(scene.objects.size())) {
    const core::Mesh& m = scene.objects[obj].mesh;
    const int tri = out.triangle.at<int>(y, x);
    if (tri < 0 || tri >= static_cast<int>(m.faces.size())) return std::nullopt;
    const auto& f = m.faces[tri];
    const cv::Vec2f b = out.barycentric.at<cv::Vec2f>(y, x);
    return (1.0 - b[0] - b[1]) * m.vertices[f[0]].cast<double>() + double(b[0]) * m.vertices[f[1]].cast<double>() +
           double(b[1]) * m.vertices[f[2]].cast<double>();
  }
  const double z = out.depth_m.at<float>(y, x);
  return out.T_world_camera * out.camera.back_project(x, y, z);
}

cv::Mat height_image(const RenderOutput& out) {
  cv::Mat h(out.depth_m.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < h.rows; ++y)
    for (int x = 0; x < h.cols; ++x) {
      const float z = out.depth_m.at<float>(y, x);
      if (z <= 0) continue;
      const Eigen::Vector3d p = out.T_world_camera * out.camera.back_project(x, y, z);
      h.at<float>(y, x) = static_cast<float>(std::max(0.0, p.z()));
    }
  return h;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up_world) {
  const Eigen::Vector3d fwd = target - eye;
  if (fwd.norm() <= 0) throw Error("look_at", "eye and target coincide");
  const Eigen::Vector3d z = fwd.normalized();
  const Eigen::Vector3d up_perp = up_world - up_world.dot(z) * z;
  if (up_perp.norm() < 1e-9) throw Error("look_at", "view direction is parallel to the up vector");
  const Eigen::Vector3d y = -up_perp.normalized();  // image y points down
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

Eigen::Isometry3d overhead_pose(double x_m, double y_m, double height_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = Eigen::Vector3d(1, 0, 0);
  T.linear().col(1) = Eigen::Vector3d(0, -1, 0);
  T.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  T.translation() = Eigen::Vector3d(x_m, y_m, height_m);
  return T;
}

core::Mesh make_plane_mesh(double size_x_m, double size_y_m, int nx, int ny, const Eigen::Isometry3d& T_world_plane) {
  if (nx < 1 || ny < 1) throw Error("make_plane_mesh", "needs at least one cell per side");
  core::Mesh m;
  const Eigen::Vector3d n = T_world_plane.linear() * Eigen::Vector3d::UnitZ();
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double u = double(i) / nx, v = double(j) / ny;
      const Eigen::Vector3d p = T_world_plane * Eigen::Vector3d((u - 0.5) * size_x_m, (0.5 - v) * size_y_m, 0.0);
      m.vertices.push_back(p.cast<float>());
      m.uvs.emplace_back(static_cast<float>(u), static_cast<float>(v));
      m.normals.push_back(n.cast<float>());
    }
  auto idx = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int tl = idx(i, j), tr = idx(i + 1, j), bl = idx(i, j + 1), br = idx(i + 1, j + 1);
      m.faces.push_back({tl, bl, br});
      m.faces.push_back({tl, br, tr});
    }
  return m;
}

RenderObject make_table(double size_x_m, double size_y_m, std::uint64_t seed) {
  RenderObject o;
  o.mesh = make_plane_mesh(size_x_m, size_y_m, 1, 1);
  o.kind = SurfaceKind::kTable;
  o.instance_id = kMaskTable;
  // Wood grain: stripes along x whose phase wanders, light fibre noise. 1 texel ≈ 4 mm.
  core::Rng rng(seed);
  const int tw = std::max(16, static_cast<int>(size_x_m / 0.004)), th = std::max(16, static_cast<int>(size_y_m / 0.004));
  o.texture.create(th, tw, CV_8UC3);
  const double base_b = rng.uniform(55, 85), base_g = rng.uniform(100, 130), base_r = rng.uniform(150, 185);
  const double freq = rng.uniform(0.25, 0.4), wobble = rng.uniform(2.0, 6.0), phase = rng.uniform(0, 6.283);
  for (int y = 0; y < th; ++y)
    for (int x = 0; x < tw; ++x) {
      const double g = 0.5 + 0.5 * std::sin(freq * y + wobble * std::sin(0.013 * x + phase) + 0.3 * std::sin(0.11 * x));
      const double k = 0.82 + 0.18 * g + rng.uniform(-0.03, 0.03);
      o.texture.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<std::uint8_t>(base_b * k), cv::saturate_cast<std::uint8_t>(base_g * k),
                    cv::saturate_cast<std::uint8_t>(base_r * k));
    }
  return o;
}

RenderObject make_backdrop(const Eigen::Vector3d& centre_world, const Eigen::Vector3d& normal_world, double size_m,
                           const cv::Vec3b& color) {
  if (normal_world.norm() <= 0) throw Error("make_backdrop", "normal must be non-zero");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal_world.normalized()).toRotationMatrix();
  T.translation() = centre_world;
  RenderObject o;
  o.mesh = make_plane_mesh(size_m, size_m, 1, 1, T);
  o.mesh.uvs.clear();
  o.color = color;
  o.kind = SurfaceKind::kBackground;
  o.instance_id = kMaskBackground;
  return o;
}

std::vector<Capsule> make_hand(const Eigen::Vector3d& grasp_world, const Eigen::Vector3d& arm_direction_world) {
  if (arm_direction_world.norm() <= 0) throw Error("make_hand", "arm direction must be non-zero");
  const Eigen::Vector3d dir = arm_direction_world.normalized();
  constexpr double kHandRadiusM = 0.03, kHandLengthM = 0.09, kForearmRadiusM = 0.035, kForearmLengthM = 0.26;
  Capsule hand;
  hand.radius_m = kHandRadiusM;
  hand.a = grasp_world + kHandRadiusM * dir;  // the hand's surface touches the grasped point
  hand.b = hand.a + kHandLengthM * dir;
  Capsule forearm;
  forearm.radius_m = kForearmRadiusM;
  forearm.a = hand.b + 0.02 * dir;
  forearm.b = forearm.a + kForearmLengthM * dir;
  forearm.color = cv::Vec3b(110, 140, 195);
  return {hand, forearm};
}

}  // namespace clothsense::simulation
