#include "clothsense/groundtruth/isolation_observer.hpp"

#include "clothsense/groundtruth/isolation_cell.hpp"

namespace clothsense::groundtruth {

IsolationObserver::IsolationObserver(const simulation::ClothWorld& world) : world_(world) {
  for (int g = 0; g < world.garment_count(); ++g)
    if (!on_table(world, g)) off_table_.insert(g);
}

void IsolationObserver::on_aside(const isolation::ExtractionRound& round, const isolation::BobAttempt& attempt) {
  lifted_.clear();
  for (int g = 0; g < world_.garment_count(); ++g)
    if (!off_table_.count(g) && mean_position(world_, g).x() > world_.table().x_max) lifted_.push_back(g);
  on_lifted(round, attempt, lifted_);
}

void IsolationObserver::on_attempt(const isolation::ExtractionRound& round, const isolation::BobAttempt& attempt) {
  ++counts_.attempts;
  const bool lifted = !lifted_.empty();
  if (lifted_.size() > 1) ++counts_.multi_picks;
  if (attempt.extracted && !lifted) ++counts_.false_success;
  if (!attempt.extracted && lifted) ++counts_.missed;
  on_scored(round, attempt, lifted_);
  for (int g = 0; g < world_.garment_count(); ++g)
    if (!on_table(world_, g)) off_table_.insert(g);
  lifted_.clear();
}

}  // namespace clothsense::groundtruth
