// core::Robot on the cloth world.

#include "clothsense/simulation/sim_robot.hpp"

#include "clothsense/core/error.hpp"

namespace clothsense::simulation {

std::optional<std::string> SimRobotOptions::validate() const {
  if (!(grasp_radius_m > 0)) return "grasp_radius_m must be > 0";
  if (!(pinch_depth_m >= 0)) return "pinch_depth_m must be >= 0";
  if (!(speed_m_s > 0)) return "speed_m_s must be > 0";
  if (!(angular_speed_rad_s > 0)) return "angular_speed_rad_s must be > 0";
  return std::nullopt;
}

SimRobot::SimRobot(ClothWorld& world, const SimRobotOptions& options)
    : world_(world), options_(options), position_(options.home_m) {
  if (auto e = options_.validate()) throw Error("SimRobot", "invalid options: " + *e);
}

void SimRobot::travel_to(const Eigen::Vector3d& p) {
  if (grasp_ && world_.grasp_active(*grasp_)) world_.move_grasp(*grasp_, p, options_.speed_m_s);
  position_ = p;
}

bool SimRobot::grasp(const Eigen::Vector3d& point_m) {
  ++attempts_;
  if (holding()) return true;
  // The open gripper comes down to the point (nothing is simulated while it moves empty), closes,
  // and holds whatever particles it reached.
  position_ = point_m;
  grasp_ = world_.grasp(point_m, options_.grasp_radius_m, options_.pinch_depth_m);
  return grasp_.has_value();
}

void SimRobot::lift(double height_m) { travel_to(Eigen::Vector3d(position_.x(), position_.y(), height_m)); }

void SimRobot::move_to(const Eigen::Vector3d& point_m) { travel_to(point_m); }

void SimRobot::release() {
  if (grasp_) {
    world_.release(*grasp_);
    grasp_.reset();
    if (options_.settle_after_release) world_.settle(options_.settle);
  }
}

void SimRobot::rotate_held(double angle_rad) {
  if (grasp_ && world_.grasp_active(*grasp_)) world_.rotate_grasp(*grasp_, angle_rad, options_.angular_speed_rad_s);
}

void SimRobot::home() { travel_to(options_.home_m); }

bool SimRobot::holding() const { return grasp_.has_value() && world_.grasp_active(*grasp_); }

}  // namespace clothsense::simulation
