// The ground-truth observer of the extraction loop on a constructed world: garments moved aside by hand, the
// loop's decisions given, so every count is known.

#include "clothsense/groundtruth/isolation_observer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "clothsense/groundtruth/isolation_cell.hpp"
#include "clothsense/simulation/garment.hpp"

namespace clothsense::groundtruth {
namespace {

/// Records what each attempt lifted, as the experiment's and the demo's observers do.
class Recorder : public IsolationObserver {
 public:
  using IsolationObserver::IsolationObserver;
  std::vector<std::vector<int>> lifted, scored;

 protected:
  void on_lifted(const isolation::ExtractionRound&, const isolation::BobAttempt&, const std::vector<int>& l) override {
    lifted.push_back(l);
  }
  void on_scored(const isolation::ExtractionRound&, const isolation::BobAttempt&, const std::vector<int>& l) override {
    scored.push_back(l);
  }
};

/// Three coarse cloths lying flat on the cell's table, 30 cm apart.
simulation::ClothWorld three_cloths() {
  simulation::ClothWorld world({}, table());
  simulation::GarmentOptions go;
  go.rest_spacing_m = 0.05;
  for (int g = 0; g < 3; ++g) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(-0.3 + 0.3 * g, 0.0, 0.01);
    world.add_garment(simulation::make_garment(core::Category::kCloth, 10 + g, go), T);
  }
  return world;
}

/// Moves garment g to the aside point beyond the table's x_max edge (where clear_pile lets items go).
void move_aside(simulation::ClothWorld& world, int g) {
  std::vector<Eigen::Vector3f> p = world.garment_positions(g);
  const float dx = static_cast<float>(world.table().x_max + 0.4 - mean_position(world, g).x());
  for (auto& v : p) v.x() += dx;
  world.set_garment_positions(g, p);
}

void attempt(Recorder& obs, bool loop_says_extracted) {
  isolation::ExtractionRound round;
  isolation::BobAttempt at;
  at.extracted = loop_says_extracted;
  round.attempts.push_back(at);
  obs.on_aside(round, at);
  obs.on_attempt(round, at);
}

TEST(IsolationObserver, CountsEveryKindOfDecisionAgainstTheWorld) {
  simulation::ClothWorld world = three_cloths();
  Recorder obs(world);
  ASSERT_TRUE(obs.off_table().empty());
  move_aside(world, 0);
  attempt(obs, true);  // one garment out, the loop says yes: a success
  attempt(obs, true);  // nothing out, the loop says yes: a false success
  move_aside(world, 1);
  move_aside(world, 2);
  attempt(obs, false);  // two garments out, the loop says no: a miss and a multi-pick
  EXPECT_EQ(obs.counts().attempts, 3);
  EXPECT_EQ(obs.counts().false_success, 1);
  EXPECT_EQ(obs.counts().missed, 1);
  EXPECT_EQ(obs.counts().multi_picks, 1);
  // Garment 0, already aside, is not lifted again by the later attempts.
  const std::vector<std::vector<int>> expected = {{0}, {}, {1, 2}};
  EXPECT_EQ(obs.lifted, expected);
  EXPECT_EQ(obs.scored, expected);
  EXPECT_EQ(obs.off_table(), (std::set<int>{0, 1, 2}));
}

}  // namespace
}  // namespace clothsense::groundtruth
