#pragma once
/// \file robot.hpp
/// The seam where a real arm plugs in (DESIGN.md, "The house"). The skills drive a Robot; the
/// simulator's SimRobot implements it, and so can a driver for real hardware.

#include <Eigen/Core>

namespace clothsense::core {

/// A single arm with a gripper over the table. Points are in the world frame [m]: the table is the
/// plane z = 0, z up.
class Robot {
 public:
  virtual ~Robot() = default;

  /// Moves the open gripper to `point_m` and closes it. True when something is held afterwards
  /// (a gripper closed above the cloth holds nothing).
  virtual bool grasp(const Eigen::Vector3d& point_m) = 0;
  /// Raises the gripper (and what it holds) to `height_m` above the table, keeping x and y.
  virtual void lift(double height_m) = 0;
  /// Moves the gripper (and what it holds) to `point_m`.
  virtual void move_to(const Eigen::Vector3d& point_m) = 0;
  /// Opens the gripper; whatever was held is let go.
  virtual void release() = 0;
  /// Rotates the held item about the vertical axis through the gripper by `angle_rad`.
  virtual void rotate_held(double angle_rad) = 0;
  /// Returns to the home pose, out of the sensors' view. Holds on to anything held.
  virtual void home() = 0;
  /// True while the gripper holds something.
  virtual bool holding() const = 0;
};

}  // namespace clothsense::core
