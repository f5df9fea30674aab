#include "clothsense/isolation/extraction.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "clothsense/core/error.hpp"
#include "support/pile_stereo_scene.hpp"

namespace clothsense::isolation {
namespace {

/// A toy world for the loop: the flat items of a PileStereoScene. The gripper takes the highest item under it if it
/// closes no more than kReachM above that item's surface; an item held aside leaves the overhead view.
class ToyWorld : public core::Robot, public OverheadSensor {
 public:
  static constexpr double kReachM = 0.005;  ///< a gripper closed higher than this above the cloth grasps nothing

  explicit ToyWorld(test::PileStereoScene scene, bool gripper_works = true)
      : scene_(std::move(scene)), gripper_works_(gripper_works) {}

  bool grasp(const Eigen::Vector3d& p) override {
    closed_at_.push_back(p);
    int best = -1;
    for (int i = 0; i < static_cast<int>(scene_.layers.size()); ++i) {
      const test::PileLayer& L = scene_.layers[static_cast<std::size_t>(i)];
      if (p.x() >= L.x0_m && p.x() < L.x1_m && p.y() >= L.y0_m && p.y() < L.y1_m &&
          (best < 0 || L.height_m > scene_.layers[static_cast<std::size_t>(best)].height_m))
        best = i;
    }
    if (gripper_works_ && best >= 0 && p.z() <= scene_.layers[static_cast<std::size_t>(best)].height_m + kReachM)
      held_ = best;
    return held_ >= 0;
  }
  void lift(double) override {}
  void move_to(const Eigen::Vector3d&) override {
    if (held_ >= 0) {  // out of the overhead view
      removed_heights_.push_back(scene_.layers[static_cast<std::size_t>(held_)].height_m);
      scene_.layers.erase(scene_.layers.begin() + held_);
      held_ = -1;
      holding_aside_ = true;
    }
  }
  void release() override { holding_aside_ = false; }
  void rotate_held(double) override {}
  void home() override { ++homes_; }
  bool holding() const override { return held_ >= 0 || holding_aside_; }

  OverheadImages capture() override {
    test::PileStereoScene s = scene_;
    s.seed = scene_.seed;  // the same texture; fresh sensor noise each time comes from the noise seed below
    const auto r = render_with_noise(s, ++captures_);
    OverheadImages im;
    im.left = r.left;
    im.right = r.right;
    im.calibration = scene_.calibration;
    return im;
  }

  const std::vector<double>& removed_heights() const { return removed_heights_; }
  const std::vector<Eigen::Vector3d>& closed_at() const { return closed_at_; }
  int homes() const { return homes_; }
  std::size_t items_left() const { return scene_.layers.size(); }

 private:
  static test::PileStereoScene::Rendered render_with_noise(const test::PileStereoScene& s, int capture) {
    auto r = s.render(1.3, 0.0);
    core::Rng rng(1000 + static_cast<std::uint64_t>(capture));
    for (cv::Mat* m : {&r.left, &r.right})
      for (int y = 0; y < m->rows; ++y)
        for (int x = 0; x < m->cols; ++x)
          for (int k = 0; k < 3; ++k) {
            uchar& v = m->at<cv::Vec3b>(y, x)[k];
            v = cv::saturate_cast<uchar>(v + rng.normal(0, 1.5));
          }
    return r;
  }

  test::PileStereoScene scene_;
  bool gripper_works_;
  int held_ = -1;
  bool holding_aside_ = false;
  int captures_ = 0, homes_ = 0;
  std::vector<double> removed_heights_;
  std::vector<Eigen::Vector3d> closed_at_;
};

test::PileStereoScene four_items(std::uint64_t seed) {
  test::PileStereoScene s = test::PileStereoScene::standard(seed);
  s.layers = {
      // 2 cm apart: one disparity step is ~1.5 cm of height on this rig
      {-0.30, -0.25, 0.05, 0.10, 0.02, {40, 40, 170}},
      {-0.10, -0.05, 0.25, 0.30, 0.04, {40, 160, 40}},
      {-0.20, 0.00, 0.05, 0.20, 0.06, {170, 50, 30}},
      {0.05, -0.30, 0.30, -0.05, 0.08, {30, 170, 190}},
  };
  return s;
}

TEST(Extraction, ToyPileIsClearedTopItemFirstSeed81) {
  ToyWorld world(four_items(81));
  // [Diss]'s loop with the clearance guard: the toy's hard colour edges leave thin strips (see PileAnalysis tests).
  // (The defaults' texture threshold is left out here: it drops enough of the toy's disparities that the 4 cm item
  // outranks the 6 cm one after the first extraction on this seed.)
  ExtractionOptions o = ExtractionOptions::diss();
  o.analysis.min_clearance_px = 3;
  const ExtractionResult r = clear_pile(world, world, o);
  EXPECT_TRUE(r.cleared) << r.stop_reason;
  EXPECT_EQ(r.stop_reason, "cleared");
  EXPECT_EQ(r.extracted, 4);
  EXPECT_EQ(world.items_left(), 0u);
  // Each time the highest item left came out.
  EXPECT_EQ(world.removed_heights(), (std::vector<double>{0.08, 0.06, 0.04, 0.02}));
  for (const ExtractionRound& round : r.rounds) {
    EXPECT_TRUE(round.extracted);
    ASSERT_FALSE(round.attempts.empty());
    EXPECT_LE(round.attempts.size(), 3u);
    // Bobbing: each attempt reaches further down than the one before.
    for (std::size_t k = 1; k < round.attempts.size(); ++k)
      EXPECT_LT(round.attempts[k].gripper_m.z(), round.attempts[k - 1].gripper_m.z());
    EXPECT_TRUE(round.attempts.back().extracted);
    EXPECT_GT(round.attempts.back().changed_fraction, o.difference.changed_fraction);
  }
}

TEST(Extraction, GripperThatNeverHoldsReachesTheMinimumHeightThenGivesUpSeed82) {
  ToyWorld world(four_items(82), /*gripper_works=*/false);
  ExtractionOptions o = ExtractionOptions::diss();
  o.analysis.min_clearance_px = 3;
  o.max_failed_rounds = 2;
  const ExtractionResult r = clear_pile(world, world, o);
  EXPECT_FALSE(r.cleared);
  EXPECT_EQ(r.stop_reason, "failed_rounds");
  EXPECT_EQ(r.extracted, 0);
  ASSERT_EQ(r.rounds.size(), 2u);
  for (const ExtractionRound& round : r.rounds) {
    ASSERT_FALSE(round.attempts.empty());
    EXPECT_DOUBLE_EQ(round.attempts.back().gripper_m.z(), o.min_height_m);
    for (const BobAttempt& a : round.attempts) {
      EXPECT_FALSE(a.extracted);
      EXPECT_GE(a.gripper_m.z(), o.min_height_m);
      EXPECT_LT(a.changed_fraction, o.difference.changed_fraction) << "only sensor noise changed";
    }
    // From just above the estimated 8 cm down to 5 mm in 1 cm steps: about 9 attempts.
    EXPECT_GE(round.attempts.size(), 8u);
  }
  EXPECT_GE(world.homes(), 2);  // after each failed round, and at the end
}

TEST(Extraction, EmptyTableIsClearedAtOnce) {
  test::PileStereoScene s = test::PileStereoScene::standard(83);
  ToyWorld world(s);
  const ExtractionResult r = clear_pile(world, world);
  EXPECT_TRUE(r.cleared);
  EXPECT_TRUE(r.rounds.empty());
  EXPECT_TRUE(world.closed_at().empty());
}

TEST(Extraction, InvalidOptionsThrow) {
  ToyWorld world(test::PileStereoScene::standard(84));
  ExtractionOptions o;
  o.reach_step_m = 0;
  EXPECT_THROW(clear_pile(world, world, o), Error);
}

}  // namespace
}  // namespace clothsense::isolation
