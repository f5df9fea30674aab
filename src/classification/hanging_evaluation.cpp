#include "clothsense/classification/hanging_evaluation.hpp"

#include "clothsense/classification/hanging_protocols.hpp"

namespace clothsense::classification {

HangingEvaluation evaluate_hanging(const HangingClassifier& model, const HangingDataset& data,
                                   const core::ProgressFn& progress) {
  HangingEvaluation e;
  for (std::size_t i = 0; i < data.size(); ++i) {
    core::report(progress, "image 1-NN", i, data.size());
    const auto p = model.predict_image(data.features[i]);
    auto& r = e.single_view[data.labels[i].category];
    r.first += p.category == data.labels[i].category;
    ++r.second;
  }
  const auto articles = views_by_article(data.labels);
  e.articles = static_cast<int>(articles.size());
  for (std::size_t a = 0; a < articles.size(); ++a) {
    core::report(progress, "article 1-NN", a, articles.size());
    std::vector<features::SilhouetteFeatures> views;
    for (int v : articles[a]) views.push_back(data.features[static_cast<std::size_t>(v)]);
    const auto p = model.predict_article(views);
    const std::string& truth = data.labels[static_cast<std::size_t>(articles[a].front())].category;
    auto& r = e.multi_view[truth];
    r.first += p.category == truth;
    ++r.second;
  }
  return e;
}

}  // namespace clothsense::classification
