#pragma once
/// \file isolation_observer.hpp
/// The ground truth of the extraction loop (isolation::clear_pile): which garments each attempt really lifted out
/// of the pile, and the loop's decisions scored against it. Used by the isolation experiment and the demo.

#include <set>
#include <vector>

#include "clothsense/isolation/extraction.hpp"
#include "clothsense/simulation/cloth_world.hpp"

namespace clothsense::groundtruth {

/// Every bobbing attempt scored against the world.
struct IsolationCounts {
  int attempts = 0;       ///< bobbing attempts
  int multi_picks = 0;    ///< attempts that lifted more than one garment out of the pile
  int false_success = 0;  ///< frame differencing said yes, no garment came out
  int missed = 0;         ///< a garment came out, frame differencing said no
};

/// Watches clear_pile on a simulated world. A garment is "lifted" by an attempt when, with the arm moved aside, it
/// is off the table (mean position beyond the table's x_max edge, on the aside side) and was on the table before.
/// Subclasses add their own records through the hooks; the counts are the same for every subclass.
class IsolationObserver : public isolation::ExtractionObserver {
 public:
  explicit IsolationObserver(const simulation::ClothWorld& world);

  void on_aside(const isolation::ExtractionRound& round, const isolation::BobAttempt& attempt) override;
  void on_attempt(const isolation::ExtractionRound& round, const isolation::BobAttempt& attempt) override;

  const IsolationCounts& counts() const { return counts_; }
  /// Garments off the table before the current attempt.
  const std::set<int>& off_table() const { return off_table_; }

 protected:
  /// With the arm aside: `lifted` = the garments this attempt took out of the pile (ground truth).
  virtual void on_lifted(const isolation::ExtractionRound& /*round*/, const isolation::BobAttempt& /*attempt*/,
                         const std::vector<int>& /*lifted*/) {}
  /// After the decision was counted, before the off-table set is updated.
  virtual void on_scored(const isolation::ExtractionRound& /*round*/, const isolation::BobAttempt& /*attempt*/,
                         const std::vector<int>& /*lifted*/) {}
  const simulation::ClothWorld& world() const { return world_; }

 private:
  const simulation::ClothWorld& world_;
  IsolationCounts counts_;
  std::set<int> off_table_;
  std::vector<int> lifted_;
};

}  // namespace clothsense::groundtruth
