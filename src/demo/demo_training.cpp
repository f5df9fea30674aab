// `clothsense demo`, stage 1: the classifiers the robot uses, trained on the fly on a small generated set whose
// articles are seeded apart from the pile's (run_demo asserts that no garment seed is shared).

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/classification/hanging_dataset.hpp"
#include "clothsense/classification/lying_training.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/report/plot.hpp"
#include "demo_stages.hpp"

namespace clothsense::demo {

using namespace clothsense::report;  // Report, markdown_table, percent, fixed, plots, statistics

namespace cls = clothsense::classification;

namespace {

/// What the generated training set gives before the classifiers are fitted.
struct TrainingSet {
  cls::HangingDataset refs;                                        ///< hanging reference views
  std::vector<std::vector<features::InstanceFeatures>> instances;  ///< per lying training article
  std::vector<int> lying_labels;
  std::vector<core::Characteristics> lying_chars;
  std::vector<features::LyingShape> lying_shapes;    ///< per lying training instance
  std::vector<std::string> lying_shape_categories;  ///< its lying category
  std::vector<cv::Mat> examples;
  std::vector<std::string> example_captions;
  std::vector<std::pair<cv::Mat, cv::Mat>> garment_views;  ///< non-skin examples for the skin detector
};

// Hanging views of one training article: `hanging_training_grasps` grasps, two views each [Diss §3.3.1].
void add_hanging_views(TrainingSet& ts, const simulation::Garment& g, core::Category cat, int article, int k,
                       std::uint64_t article_seed, const cls::HangingViewOptions& view_options, const DemoOptions& o) {
  auto& refs = ts.refs;
  auto& garment_views = ts.garment_views;
  auto& examples = ts.examples;
  auto& example_captions = ts.example_captions;
  for (int gr = 0; gr < o.hanging_training_grasps; ++gr) {
    const HangingGrasp h = hang_and_look(g, core::derive_seed(article_seed, 100 + static_cast<std::uint64_t>(gr)), o);
    for (int v = 0; v < 2; ++v) {
      cls::HangingViewLabel label;
      label.id = "train_a" + std::to_string(article) + "_g" + std::to_string(gr) + (v == 0 ? "_front" : "_side");
      label.article = article;
      label.category = core::category_name(cat);
      refs.labels.push_back(label);
      refs.features.push_back(cls::hanging_view_features(
          v == 0 ? h.front : h.side, v == 0 ? h.front_background : h.side_background, view_options));
      refs.color_files.push_back("");
      refs.background_files.push_back("");
      refs.silhouette_iou.push_back(std::nan(""));
    }
    if (gr == 0) garment_views.push_back({h.front, h.front_silhouette});
    if (k == 0 && gr == 0) {
      examples.push_back(crop_to_item(h.front, h.front_background));
      example_captions.push_back(core::category_name(cat));
    }
  }
}

// Lying instances of one training article: 1 flat + drops [Diss §3.3.2.2].
void add_lying_instances(TrainingSet& ts, const simulation::Garment& g, core::Category cat, std::uint64_t article_seed,
                         const std::vector<std::string>& lying_categories, const DemoOptions& o) {
  auto& instances = ts.instances;
  auto& lying_labels = ts.lying_labels;
  auto& lying_chars = ts.lying_chars;
  const auto lc = core::lying_category(cat);
  if (lc) {
    std::vector<features::InstanceFeatures> inst;
    for (int i = 0; i < o.lying_instances; ++i) {
      LyingInstanceView v = lay_and_look(g, i, core::derive_seed(article_seed, 200 + static_cast<std::uint64_t>(i)), o, false);
      inst.push_back(std::move(v.features));
      ts.lying_shapes.push_back(std::move(v.shape));
      ts.lying_shape_categories.push_back(*lc);
    }
    instances.push_back(std::move(inst));
    lying_labels.push_back(
        static_cast<int>(std::find(lying_categories.begin(), lying_categories.end(), *lc) - lying_categories.begin()));
    lying_chars.push_back(g.characteristics);
  }
}

// L-C-S-H with [Diss]'s settings and with (*) of the lying experiment, codebooks learned on these training
// instances only; and the outline SVM.
void train_lying(TrainedClassifiers& out, const TrainingSet& ts, const DemoOptions& o) {
  const auto& instances = ts.instances;
  const auto& lying_labels = ts.lying_labels;
  const auto& lying_chars = ts.lying_chars;
  // L-C-S-H with [Diss]'s settings (libsvm defaults, the C level by sign, masks by backward elimination on the
  // training predictions, means from ground truth); codebooks learned on these training instances only.
  features::ArticleFeatureBuilder builder;
  std::vector<const features::InstanceFeatures*> pooled;
  for (const auto& a : instances)
    for (const auto& i : a) pooled.push_back(&i);
  builder.fit(pooled);
  Eigen::MatrixXd vectors(static_cast<Eigen::Index>(instances.size()), features::kLowLevelSize);
  for (std::size_t a = 0; a < instances.size(); ++a)
    vectors.row(static_cast<Eigen::Index>(a)) = cls::to_eigen(builder.article_vector(instances[a])).transpose();
  // [Diss]'s SVM settings and ours (the defaults, (*) of the lying experiment); the C level uses the sign only.
  cls::LcshOptions lo = cls::lying_training_options(cls::LcshOptions::diss(), features::FeatureSet::kLocalAndGlobal, o.seed, false);
  lo.characteristic_svm.probability = false;
  out.lying = cls::LcshModel::train(out.lying_categories, vectors, lying_labels, lying_chars, lo);
  cls::LcshOptions li = cls::lying_training_options(cls::LcshOptions{}, features::FeatureSet::kLocalAndGlobal, o.seed, false);
  li.characteristic_svm.probability = false;
  out.lying_improved = cls::LcshModel::train(out.lying_categories, vectors, lying_labels, lying_chars, li);
  out.lying_improved.set_feature_builder(builder);
  out.lying.set_feature_builder(std::move(builder));
  // Ours, the best measured (experiment lying): the outline SVM on the same training instances.
  cls::LyingShapeOptions so;
  so.seed = core::derive_seed(o.seed, 92);
  out.lying_outline = cls::LyingShapeClassifier::train(ts.lying_shapes, ts.lying_shape_categories, so);
}

}  // namespace

TrainedClassifiers train_classifiers(const DemoOptions& o, const core::ProgressFn& progress) {
  TrainedClassifiers out;
  const std::uint64_t root = core::derive_seed(o.seed, 0x7a11);  // the training set's own seed tree
  const auto& cats = demo_categories();
  out.lying_categories = demo_lying_categories();
  for (core::Category c : cats) out.hanging_categories.push_back(core::category_name(c));

  TrainingSet ts;
  const cls::HangingViewOptions view_options;  // [Diss §3.3.1]: background subtraction, pixels as they come
  const std::size_t total = cats.size() * static_cast<std::size_t>(o.training_articles);
  std::size_t done = 0;
  for (std::size_t c = 0; c < cats.size(); ++c) {
    for (int k = 0; k < o.training_articles; ++k) {
      core::report(progress, "training set: " + core::category_name(cats[c]), done, total);
      const int article = static_cast<int>(c) * 100 + k;
      const std::uint64_t article_seed = core::derive_seed(root, static_cast<std::uint64_t>(article));
      const simulation::Garment g = make_demo_garment(cats[c], core::derive_seed(article_seed, 1), o);
      out.garment_seeds.push_back(g.seed);
      add_hanging_views(ts, g, cats[c], article, k, article_seed, view_options, o);
      add_lying_instances(ts, g, cats[c], article_seed, out.lying_categories, o);
      ++done;
    }
  }
  core::report(progress, "training classifiers", done, total + 1);

  cls::HangingClassifierOptions ho;  // the defaults: the best test measured, m_i = 95th percentile
  ho.view = view_options;
  out.hanging_views = static_cast<int>(ts.refs.size());
  out.hanging = std::make_unique<cls::HangingClassifier>(std::move(ts.refs), ho);
  train_lying(out, ts, o);
  out.lying_articles = static_cast<int>(ts.instances.size());
  out.lying_instances = o.lying_instances;
  out.examples = image_strip(ts.examples, ts.example_captions, 160);

  // The tracker's skin detector, from the hands holding a training shirt of its own seed.
  core::report(progress, "training the skin detector", total, total + 1);
  const simulation::Garment skin_shirt =
      make_demo_garment(core::Category::kShortSleeveShirt, core::derive_seed(root, 0x5c1), o);
  out.garment_seeds.push_back(skin_shirt.seed);
  out.skin = train_skin_detector(skin_shirt, core::derive_seed(root, 0x5c2), o, ts.garment_views, &out.skin_pixels);
  core::report(progress, "training classifiers", total + 1, total + 1);
  return out;
}

}  // namespace clothsense::demo
