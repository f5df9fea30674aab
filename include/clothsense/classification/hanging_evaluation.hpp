#pragma once
/// \file hanging_evaluation.hpp
/// A trained hanging classifier scored on a labelled dataset: image 1-NN of every view and article 1-NN with all of
/// an article's views [Diss §3.5.1].

#include <map>
#include <string>
#include <utility>

#include "clothsense/classification/hanging_classifier.hpp"
#include "clothsense/classification/hanging_dataset.hpp"
#include "clothsense/core/progress.hpp"

namespace clothsense::classification {

struct HangingEvaluation {
  using Counts = std::map<std::string, std::pair<int, int>>;  ///< category → (correct, total)
  Counts single_view;  ///< one count per view
  Counts multi_view;   ///< one count per article
  int articles = 0;
};

HangingEvaluation evaluate_hanging(const HangingClassifier& model, const HangingDataset& data,
                                   const core::ProgressFn& progress = {});

}  // namespace clothsense::classification
