#pragma once
/// \file sim_robot.hpp
/// core::Robot on a ClothWorld: one arm with a gripper; every motion is simulated.

#include <Eigen/Core>
#include <optional>
#include <string>

#include "clothsense/core/robot.hpp"
#include "clothsense/simulation/cloth_world.hpp"

namespace clothsense::simulation {

struct SimRobotOptions {
  double grasp_radius_m = 0.02;        ///< particles within this distance of the gripper are grasped [m]
  /// > 0: of those, only the ones no lower than this below the highest (the top layer); 0 = all (ClothWorld::grasp)
  double pinch_depth_m = 0;
  double speed_m_s = 0.3;              ///< linear speed of moves [m/s]
  double angular_speed_rad_s = 1.5;    ///< rotation speed [rad/s]
  Eigen::Vector3d home_m{0.0, 0.9, 1.0};  ///< home pose, out of the overhead view [m]
  bool settle_after_release = true;    ///< settle the world after release()
  SettleOptions settle;                ///< used after release
  std::optional<std::string> validate() const;
};

/// The robot of the simulated world. It does not own the world; the world must outlive it.
/// The gripper starts at home.
class SimRobot : public core::Robot {
 public:
  explicit SimRobot(ClothWorld& world, const SimRobotOptions& options = {});

  bool grasp(const Eigen::Vector3d& point_m) override;
  void lift(double height_m) override;
  void move_to(const Eigen::Vector3d& point_m) override;
  void release() override;
  void rotate_held(double angle_rad) override;
  void home() override;
  bool holding() const override;

  /// Current gripper position (world frame) [m].
  const Eigen::Vector3d& gripper_position() const { return position_; }
  /// Grasp attempts and successes so far.
  int grasp_attempts() const { return attempts_; }
  ClothWorld& world() { return world_; }

 private:
  void travel_to(const Eigen::Vector3d& point_m);
  ClothWorld& world_;
  SimRobotOptions options_;
  Eigen::Vector3d position_;
  std::optional<GraspId> grasp_;
  int attempts_ = 0;
};

}  // namespace clothsense::simulation
