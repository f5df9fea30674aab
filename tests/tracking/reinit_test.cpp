// Reinitialisation after a release and regrasp [Diss §5.4.3]: the support plane (table) under a held sheet, the
// grasp points of the hands, and where the canonical model is placed. Ground truth by construction: an analytic
// ray-cast of a held rectangle, a table plane below a camera pitched down by 15 degrees, skin-coloured hand discs
// and a far wall.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/segmentation/skin_detector.hpp"
#include "clothsense/tracking/mesh_tracker.hpp"
#include "clothsense/tracking/support_plane.hpp"

namespace clothsense::tracking {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Object ids of the rendered id image.
enum : uchar { kWallId = 0, kSheetId = 1, kTableId = 2, kHandId = 3 };

struct HeldScene {
  core::Camera camera = core::Camera::kinect();
  double pitch_rad = 15 * kPi / 180;  ///< the camera looks down by this much (as the track sequences' sensor)
  // The sheet: centre, axes (u = R e_x, v = R e_y, normal R e_z) and size [m], camera frame.
  Eigen::Vector3d centre{0, 0.0, 1.2};
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double width_m = 0.40, height_m = 0.30;
  bool table = true;
  double table_below_m = 0;  ///< camera height above the table; 0 = touching the sheet's lowest point (see below)
  std::vector<Eigen::Vector3d> hands;  ///< skin discs (fronto-parallel, 1 cm in front of their point)
  double hand_radius_m = 0.03;
  double wall_m = 3.0;
  cv::Vec3b sheet_bgr{200, 120, 40}, table_bgr{90, 140, 90}, hand_bgr{120, 160, 215}, wall_bgr{110, 110, 110};

  /// The world's up direction in the camera frame (the camera pitched down by pitch_rad).
  Eigen::Vector3d up() const { return Eigen::Vector3d(0, -std::cos(pitch_rad), -std::sin(pitch_rad)); }
  /// Height of the camera above the table: table_below_m, or the sheet's lowest corner's depth below the camera.
  double camera_height() const {
    if (table_below_m > 0) return table_below_m;
    double h = 0;
    for (double a : {-0.5, 0.5})
      for (double b : {-0.5, 0.5}) {
        const Eigen::Vector3d p = centre + R * Eigen::Vector3d(a * width_m, b * height_m, 0);
        h = std::max(h, -up().dot(p));
      }
    return h;
  }
  /// The sheet's top corners (v = -height/2: image up), left then right.
  std::array<Eigen::Vector3d, 2> top_corners() const {
    return {centre + R * Eigen::Vector3d(-0.5 * width_m, -0.5 * height_m, 0),
            centre + R * Eigen::Vector3d(0.5 * width_m, -0.5 * height_m, 0)};
  }

  core::RgbdFrame render(cv::Mat* ids = nullptr) const {
    core::RgbdFrame f;
    f.camera = camera;
    f.color = cv::Mat(camera.height, camera.width, CV_8UC3);
    f.depth_m = cv::Mat(camera.height, camera.width, CV_32F);
    cv::Mat id(camera.height, camera.width, CV_8U);
    const Eigen::Vector3d n = R.col(2), u = up();
    const double h = camera_height();
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        const Eigen::Vector3d d((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1.0);
        double best = wall_m;
        uchar what = kWallId;
        const double ts = n.dot(centre) / n.dot(d);
        if (ts > 0) {
          const Eigen::Vector3d q = R.transpose() * (ts * d - centre);
          if (std::abs(q.x()) <= width_m / 2 && std::abs(q.y()) <= height_m / 2 && ts < best) best = ts, what = kSheetId;
        }
        if (table && u.dot(d) < 0) {
          const double tt = -h / u.dot(d);
          if (tt < best) best = tt, what = kTableId;
        }
        for (const auto& p : hands) {
          const double th = p.z() - 0.01;
          if (th > 0 && th < best && (th * d - Eigen::Vector3d(p.x(), p.y(), th)).norm() < hand_radius_m)
            best = th, what = kHandId;
        }
        f.depth_m.at<float>(y, x) = static_cast<float>(best);
        id.at<uchar>(y, x) = what;
        f.color.at<cv::Vec3b>(y, x) = what == kSheetId ? sheet_bgr : what == kTableId ? table_bgr
                                      : what == kHandId  ? hand_bgr
                                                         : wall_bgr;
      }
    if (ids) *ids = id;
    return f;
  }
};

// Distance of a point from the plane of the scene's sheet [m].
double off_sheet(const HeldScene& s, const Eigen::Vector3d& p) { return std::abs(s.R.col(2).dot(p - s.centre)); }

double mean_off_sheet(const HeldScene& s, const Eigen::Matrix3Xd& V) {
  double sum = 0;
  for (int i = 0; i < V.cols(); ++i) sum += off_sheet(s, V.col(i));
  return sum / static_cast<double>(V.cols());
}

TrackerOptions held_options() {
  TrackerOptions o;
  o.variant = EnergyVariant::parse("S+D+B");  // a uniform sheet: no features
  o.segmentation.first_frame_mu_d_m = 1.2;
  return o;
}

// A tracker started on the scene's first frame with the true sheet mask; tracks that frame.
MeshTracker start_on(const HeldScene& s, const TrackerOptions& o,
                     std::shared_ptr<const segmentation::SkinDetector> skin = nullptr) {
  cv::Mat ids;
  const core::RgbdFrame f0 = s.render(&ids);
  auto mesh = generate_mesh(ids == kSheetId, f0.depth_m, f0.camera);
  if (!mesh) throw Error("test", "no mesh");
  MeshTracker tracker(*mesh, o, std::move(skin));
  tracker.track(f0, cv::Mat(ids == kSheetId));
  return tracker;
}

std::shared_ptr<const segmentation::SkinDetector> skin_from(const HeldScene& s) {
  cv::Mat ids;
  const core::RgbdFrame f = s.render(&ids);
  auto d = std::make_shared<segmentation::SkinDetector>();
  d->add_training_image(f.color, ids == kHandId);
  return d;
}

// ---------------------------------------------------------------------------------------------- support plane
TEST(SupportPlane, FindsTheTableUnderAHeldSheetWithin1DegreeAnd5mm) {
  HeldScene s;
  s.table_below_m = 0.75;
  const core::RgbdFrame f = s.render();
  const auto p = find_support_plane(f);
  ASSERT_TRUE(p.has_value());
  constexpr double kAngleTolDeg = 1.0;  // exact depth: only the least-squares fit on sampled pixels
  constexpr double kOffsetTolM = 0.005;
  EXPECT_LT(std::acos(std::min(1.0, p->normal.dot(s.up()))) * 180 / kPi, kAngleTolDeg);
  EXPECT_NEAR(p->offset, 0.75, kOffsetTolM);
  // Every table pixel is marked, no sheet pixel 5 cm or more above the table is.
  cv::Mat ids;
  s.render(&ids);
  const cv::Mat marked = support_plane_mask(f, *p, 0.03);
  EXPECT_EQ(cv::countNonZero(marked & (ids == kTableId)), cv::countNonZero(ids == kTableId));
  EXPECT_EQ(cv::countNonZero(marked & (ids == kSheetId)), 0);
}

TEST(SupportPlane, NoneInADepthStepSceneWithoutATable) {
  // A fronto-parallel sheet in front of a wall: many oblique planes pass through both depths, none faces up.
  HeldScene s;
  s.table = false;
  EXPECT_FALSE(find_support_plane(s.render()).has_value());
  SupportPlaneOptions bad;
  bad.max_tilt_deg = 0;
  EXPECT_THROW(find_support_plane(s.render(), bad), Error);
}

TEST(SegmentGarment, DropsTheTableJoinedToTheHeldSheet) {
  // The sheet's lower edge rests on the table at its own depth: the graph cut joins the two ([Diss]).
  HeldScene s;
  cv::Mat ids;
  const core::RgbdFrame f = s.render(&ids);
  GarmentSegmentationOptions diss;
  diss.exclude_support = GarmentSegmentationOptions::SupportExclusion::kOff;
  const cv::Mat joined = segment_garment(f, nullptr, diss, 1.2, {}, central_prior(f.depth_m.size()));
  EXPECT_GT(cv::countNonZero(joined & (ids == kTableId)), 2000) << "the scene should join table and sheet";
  GarmentSegmentationOptions ours;  // default: kAlways
  const cv::Mat mask = segment_garment(f, nullptr, ours, 1.2, {}, central_prior(f.depth_m.size()));
  EXPECT_EQ(cv::countNonZero(mask & (ids == kTableId)), 0);
  // Only the sheet's lowest 3 cm (support_margin_m, ~10 % of its 30 cm height) may go with the table.
  EXPECT_GT(cv::countNonZero(mask & (ids == kSheetId)), 0.85 * cv::countNonZero(ids == kSheetId));
}

TEST(SupportPlane, FirstFrameDepthLeavesTheTableOut) {
  // A narrow sheet (12 cm) resting on the table: most of the central ninth is table, whose median lies beyond.
  HeldScene s;
  s.width_m = 0.12;
  const core::RgbdFrame f = s.render();
  EXPECT_GT(central_depth_m(f), 1.4);
  constexpr double kSheetDepthTolM = 0.001;  // a fronto-parallel sheet at exactly 1.2 m
  EXPECT_NEAR(central_depth_m(f, support_pixels(f, GarmentSegmentationOptions{})), 1.2, kSheetDepthTolM);
  GarmentSegmentationOptions diss;
  diss.exclude_support = GarmentSegmentationOptions::SupportExclusion::kOff;
  EXPECT_TRUE(support_pixels(f, diss).empty());
}

// ---------------------------------------------------------------------------------------------- placement
TEST(Reinit, PlacedModelLiesOnTheHeldSheetNotTheTable) {
  HeldScene s0;
  s0.table = false;
  MeshTracker tracker = start_on(s0, held_options());
  // Regrasped: the sheet turned in its plane by 20 degrees, resting on the table.
  HeldScene s1;
  s1.R = Eigen::AngleAxisd(20 * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const core::RgbdFrame f1 = s1.render();
  GarmentSegmentationOptions diss;
  diss.exclude_support = GarmentSegmentationOptions::SupportExclusion::kOff;
  const cv::Mat joined = segment_garment(f1, nullptr, diss, 1.2, {}, central_prior(f1.depth_m.size()));
  const cv::Mat mask = segment_garment(f1, nullptr, GarmentSegmentationOptions{}, 1.2, {}, central_prior(f1.depth_m.size()));
  const auto V_diss = tracker.place_canonical_model(f1, joined);
  const auto V = tracker.place_canonical_model(f1, mask);
  ASSERT_TRUE(V_diss && V);
  // Truth: the first frame's fitted mesh turned with the sheet about its centre.
  const Eigen::Matrix3Xd truth = (s1.R * (tracker.reference_vertices().colwise() - s0.centre)).colwise() + s1.centre;
  auto rms = [&](const Eigen::Matrix3Xd& X) { return std::sqrt((X - truth).colwise().squaredNorm().mean()); };
  // [Diss]: the plane and centroid of garment + table points (more table than garment here) put the model well
  // below and in front of the sheet.
  constexpr double kOffM = 0.10;
  EXPECT_GT(rms(*V_diss), kOffM);
  // Without the table: on the sheet (depth exact, vertices from bilinear depth, the trimmed lower edge tilts
  // the plane a little), and where it is within the 3 cm strip of the lower edge that went with the table
  // (the centroid moves up by about half of it).
  constexpr double kOnSheetM = 0.005, kPlacedM = 0.03;
  EXPECT_LT(mean_off_sheet(s1, *V), kOnSheetM);
  EXPECT_LT(rms(*V), kPlacedM) << "RMS " << rms(*V) * 1000 << " mm, [Diss] " << rms(*V_diss) * 1000 << " mm";
}

TEST(Reinit, GraspPlacementPutsTheModelOnTheRegraspedSheetWithin1cm) {
  HeldScene s0;
  s0.table = false;
  for (const auto& c : s0.top_corners()) s0.hands.push_back(c);
  const auto skin = skin_from(s0);
  MeshTracker tracker = start_on(s0, held_options(), skin);
  ASSERT_EQ(tracker.reference_grasp_points().size(), 2u);
  // The grasp point is where the hand meets the sheet: the sheet pixels within 6 px (~1.4 cm at 1.2 m) of the
  // rim of the 3 cm disc centred on the corner, i.e. up to the radius plus that band inward of the corner.
  const double kGraspTolM = s0.hand_radius_m + 0.015;
  EXPECT_LT((tracker.reference_grasp_points()[0].point_m - s0.top_corners()[0]).norm(), kGraspTolM);
  EXPECT_LT((tracker.reference_grasp_points()[1].point_m - s0.top_corners()[1]).norm(), kGraspTolM);
  // Regrasped: turned in its plane by 25 degrees, moved 6 cm right and 5 cm nearer, the hands on its corners.
  HeldScene s1 = s0;
  s1.R = Eigen::AngleAxisd(25 * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s1.centre += Eigen::Vector3d(0.06, 0, -0.05);
  s1.hands.clear();
  for (const auto& c : s1.top_corners()) s1.hands.push_back(c);
  cv::Mat ids;
  const core::RgbdFrame f1 = s1.render(&ids);
  const auto grasp = find_grasp_points(f1, skin->detect(f1.color), ids == kSheetId);
  ASSERT_EQ(grasp.size(), 2u);
  const auto V = tracker.place_canonical_model(f1, ids == kSheetId, grasp);
  ASSERT_TRUE(V.has_value());
  // Truth: the first frame's fitted mesh moved rigidly with the sheet.
  const Eigen::Matrix3d dR = s1.R * s0.R.transpose();
  const Eigen::Matrix3Xd truth = (dR * (tracker.reference_vertices().colwise() - s0.centre)).colwise() + s1.centre;
  const double rms = std::sqrt((*V - truth).colwise().squaredNorm().mean());
  constexpr double kPlacementTolM = 0.01;  // both grasp points err alike (same rim offset), so they mostly cancel
  EXPECT_LT(rms, kPlacementTolM) << "RMS " << rms * 1000 << " mm";
}

// ---------------------------------------------------------------------------------------------- loss and recovery
TEST(Reinit, RecoversOnlyOnceTwoHandsHoldTheSheetSpreadAgain) {
  HeldScene s0;
  s0.table = false;
  for (const auto& c : s0.top_corners()) s0.hands.push_back(c);
  const auto skin = skin_from(s0);
  // Released: one hand holds a small crumpled patch.
  HeldScene crumpled = s0;
  crumpled.width_m = 0.12, crumpled.height_m = 0.10;
  crumpled.hands = {crumpled.top_corners()[0]};
  // Back to full area but held by one hand only, then by both.
  HeldScene one = s0;
  one.hands = {s0.top_corners()[0]};
  for (bool regrasp_rule : {true, false}) {
    TrackerOptions o = held_options();
    o.recover_on_regrasp = regrasp_rule;
    MeshTracker tracker = start_on(s0, o, skin);
    EXPECT_TRUE(tracker.track(crumpled.render()).lost);
    const auto r1 = tracker.track(one.render());
    EXPECT_EQ(r1.grasp_points, 1);
    EXPECT_EQ(r1.lost, regrasp_rule) << "regrasp rule " << regrasp_rule;
    EXPECT_EQ(r1.reinitialised, !regrasp_rule);
    if (regrasp_rule) {
      const auto r2 = tracker.track(s0.render());
      EXPECT_EQ(r2.grasp_points, 2);
      EXPECT_FALSE(r2.lost);
      EXPECT_TRUE(r2.reinitialised);
    }
  }
}

TEST(Reinit, MeshIsFrozenWhileLostAsDissAndFollowsTheDataOtherwise) {
  HeldScene s0;
  s0.table = false;
  HeldScene crumpled = s0;
  crumpled.width_m = 0.12, crumpled.height_m = 0.10;
  crumpled.centre += Eigen::Vector3d(0, 0, -0.1);  // and 10 cm nearer
  for (bool track_on : {false, true}) {
    TrackerOptions o = held_options();
    o.track_while_lost = track_on;
    MeshTracker tracker = start_on(s0, o);
    const Eigen::Matrix3Xd before = tracker.mesh().vertices;
    const auto r = tracker.track(crumpled.render());
    EXPECT_TRUE(r.lost);
    const double moved = (r.vertices - before).colwise().norm().maxCoeff();
    if (track_on) {
      EXPECT_GT(r.iterations, 0);
      constexpr double kFollowsM = 0.02;  // pulled toward the patch 10 cm nearer
      EXPECT_GT(moved, kFollowsM);
    } else {
      EXPECT_EQ(r.iterations, 0);
      EXPECT_EQ(moved, 0.0);
    }
  }
}

TEST(Reinit, FindGraspPointsRejectsBadMasksAndKeepsOnlyHandsTouchingTheGarment) {
  HeldScene s;
  s.table = false;
  s.hands = {s.top_corners()[0], Eigen::Vector3d(0.35, -0.2, 1.2)};  // the second hand far from the sheet
  cv::Mat ids;
  const core::RgbdFrame f = s.render(&ids);
  const auto g = find_grasp_points(f, ids == kHandId, ids == kSheetId);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_LT((g[0].point_m - s.top_corners()[0]).norm(), s.hand_radius_m + 0.015);  // as above
  EXPECT_THROW(find_grasp_points(f, cv::Mat(10, 10, CV_8U), ids == kSheetId), Error);
}

}  // namespace
}  // namespace clothsense::tracking

// ---------------------------------------------------------------------------------------------- frame cache
namespace clothsense::tracking {
namespace {

// One run of a video: the start, then every later frame.
std::vector<TrackFrameResult> run_video(const std::vector<core::RgbdFrame>& video, const TrackerOptions& o,
                                        const std::shared_ptr<const segmentation::SkinDetector>& skin,
                                        const std::shared_ptr<FrameCache>& cache) {
  TrackerStartOptions so;
  so.cache = cache;
  TrackerStart started = MeshTracker::start(video[0], o, skin, so);
  std::vector<TrackFrameResult> out{started.first};
  if (!started.tracker) return out;
  for (std::size_t t = 1; t < video.size(); ++t) out.push_back(started.tracker->track(video[t]));
  return out;
}

TEST(FrameCache, EveryRunOfAHeldSheetVideoGivesTheSameBytesWithTheSharedCacheAsWithout) {
  // A held sheet over a table (support plane) with two skin-coloured hands, moved, released to a crumpled patch
  // held by one hand, spread again by one hand, then by both: every stage that reads the cache is reached.
  HeldScene s0;
  for (const auto& c : s0.top_corners()) s0.hands.push_back(c);
  const auto skin = skin_from(s0);
  HeldScene moved = s0;
  moved.centre += Eigen::Vector3d(0.01, 0.005, -0.01);
  moved.hands.clear();
  for (const auto& c : moved.top_corners()) moved.hands.push_back(c);
  HeldScene crumpled = s0;
  crumpled.width_m = 0.12, crumpled.height_m = 0.10;
  crumpled.hands = {crumpled.top_corners()[0]};
  HeldScene one = s0;
  one.hands = {s0.top_corners()[0]};
  const std::vector<core::RgbdFrame> video{s0.render(), moved.render(), crumpled.render(), one.render(),
                                           s0.render()};
  std::vector<TrackerOptions> runs{TrackerOptions{}, held_options(), TrackerOptions::diss(), TrackerOptions{}};
  runs[3].placement = TrackerOptions::Placement::kPrincipalAxes;  // the same segmentation as runs[0]
  runs.push_back(held_options());
  runs.back().correspondence_source = CorrespondenceSource::kFeatures;
  runs.back().variant = EnergyVariant::parse("S+D+C+B");
  const auto cache = std::make_shared<FrameCache>();
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto plain = run_video(video, runs[k], skin, nullptr);
    const auto cached = run_video(video, runs[k], skin, cache);
    ASSERT_EQ(plain.size(), cached.size()) << "run " << k;
    for (std::size_t t = 0; t < plain.size(); ++t) {
      SCOPED_TRACE("run " + std::to_string(k) + " frame " + std::to_string(t));
      const TrackFrameResult &a = plain[t], &b = cached[t];
      EXPECT_EQ(cv::countNonZero(a.mask != b.mask), 0);
      EXPECT_EQ(a.vertices, b.vertices);  // bit for bit
      EXPECT_EQ(a.lost, b.lost);
      EXPECT_EQ(a.reinitialised, b.reinitialised);
      EXPECT_EQ(a.grasp_points, b.grasp_points);
      EXPECT_EQ(a.grasp_span_m, b.grasp_span_m);
      EXPECT_EQ(a.mu_d_m, b.mu_d_m);
      EXPECT_EQ(a.energy, b.energy);
      EXPECT_EQ(a.iterations, b.iterations);
      EXPECT_EQ(a.features, b.features);
      EXPECT_EQ(a.correspondences, b.correspondences);
    }
  }
  EXPECT_GT(cache->hits(), 0);
  // The video reaches a loss and a recovery, so the lost-frame stages ran.
  const auto r = run_video(video, runs[0], skin, cache);
  EXPECT_TRUE(r[2].lost);
}

TEST(FrameCache, ServesTheFirstFrameMaskOnlyForEqualOptionsAndAHeldDetector) {
  HeldScene s0;
  for (const auto& c : s0.top_corners()) s0.hands.push_back(c);
  const auto skin = skin_from(s0);
  const core::RgbdFrame f = s0.render();
  FrameCache cache;
  GarmentSegmentationOptions o;
  o.first_frame_mu_d_m = 1.2;
  const cv::Mat m = segment_first_frame(f, skin.get(), o, &cache);
  EXPECT_FALSE(cache.first_frame_mask(f, skin.get(), o)) << "a detector not held is not served";
  cache.hold(skin);
  EXPECT_EQ(cv::countNonZero(segment_first_frame(f, skin.get(), o, &cache) != m), 0);
  ASSERT_TRUE(cache.first_frame_mask(f, skin.get(), o));
  GarmentSegmentationOptions other = o;
  other.support_plane.seed = 2;
  EXPECT_FALSE(cache.first_frame_mask(f, skin.get(), other));
  EXPECT_FALSE(cache.first_frame_mask(s0.render(), skin.get(), o)) << "another frame's buffers";
  EXPECT_TRUE(same_options(o, o));
  EXPECT_FALSE(same_options(o, other));
}

TEST(FrameCache, ServesFeaturesOnlyForAMaskEqualPixelForPixel) {
  HeldScene s0;
  for (const auto& c : s0.top_corners()) s0.hands.push_back(c);
  cv::Mat ids;
  const core::RgbdFrame f = s0.render(&ids);
  const cv::Mat mask = ids != kWallId;  // sheet, hands and table: corners to detect (the sheet is uniform)
  const auto detector = make_feature_detector(FeatureKind::kSift, 600);
  const Features direct = detector->detect(f.color, mask);
  ASSERT_GT(direct.size(), 0u);
  auto same = [&](const Features& a) {
    return a.size() == direct.size() && a.descriptors.size() == direct.descriptors.size() &&
           cv::countNonZero(a.descriptors != direct.descriptors) == 0 && a.keypoints[0].pt == direct.keypoints[0].pt;
  };
  FrameCache cache;
  EXPECT_TRUE(same(cache.features(f, mask, FeatureKind::kSift, 600, *detector)));
  EXPECT_EQ(cache.hits(), 0);
  EXPECT_TRUE(same(cache.features(f, mask.clone(), FeatureKind::kSift, 600, *detector)));
  EXPECT_EQ(cache.hits(), 1);
  cv::Mat other = mask.clone();
  other.at<uchar>(0, 0) = 255;  // one pixel more
  cache.features(f, other, FeatureKind::kSift, 600, *detector);
  EXPECT_EQ(cache.hits(), 1);
  const auto fewer = make_feature_detector(FeatureKind::kSift, 50);
  EXPECT_LE(cache.features(f, mask, FeatureKind::kSift, 50, *fewer).size(), 50u);
  EXPECT_EQ(cache.hits(), 1) << "another detector";
}

}  // namespace
}  // namespace clothsense::tracking
