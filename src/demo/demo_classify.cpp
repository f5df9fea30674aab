// `clothsense demo`, stages 3 and 4: each isolated item classified hanging (multi-view by re-grasping,
// [Diss §3.5.1]) and lying on the table (L-C-S-H, [Diss §3.3.2–3.6]).

#include "clothsense/classification/hanging_dataset.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/report/plot.hpp"
#include "demo_stages.hpp"

namespace clothsense::demo {

using namespace clothsense::report;  // Report, markdown_table, percent, fixed, plots, statistics

namespace cls = clothsense::classification;

HangingOutcome classify_hanging(const simulation::Garment& garment, std::uint64_t seed, const DemoOptions& o,
                                const cls::HangingClassifier& classifier) {
  HangingOutcome out;
  std::vector<features::SilhouetteFeatures> views;
  std::vector<cv::Mat> images;
  std::vector<std::string> captions;
  // Each grasp is a re-grasp at the hanging station: the item is held at another (seeded) point, seen from the
  // front, turned 90° and seen again [Diss §3.3.1, §3.5.1].
  // Departure from Diss §3.5.1 (a simulation shortcut): each re-grasp is a fresh hang scene of the same article in a
  // world of its own, not the item as the pile's world left it in the gripper (that world simulates every garment
  // of the pile at every step).
  for (int g = 0; g < o.hanging_query_grasps; ++g) {
    const HangingGrasp h = hang_and_look(garment, core::derive_seed(seed, 100 + static_cast<std::uint64_t>(g)), o);
    for (int v = 0; v < 2; ++v) {
      const features::SilhouetteFeatures f = cls::hanging_view_features(
          v == 0 ? h.front : h.side, v == 0 ? h.front_background : h.side_background, classifier.options().view);
      const cls::HangingImagePrediction p = classifier.predict_image(f);
      out.view_predictions.push_back(p.category);
      views.push_back(f);
      images.push_back(v == 0 ? crop_to_item(h.front, h.front_background) : crop_to_item(h.side, h.side_background));
      captions.push_back("grasp " + std::to_string(g + 1) + (v == 0 ? " front: " : " side: ") + p.category);
    }
  }
  const cls::HangingArticlePrediction ap = classifier.predict_article(views);
  out.predicted = ap.category;
  out.category_distances = ap.category_distances;
  out.strip = image_strip(images, captions, 200);
  return out;
}

LyingOutcome classify_lying(const simulation::Garment& garment, std::uint64_t seed, const DemoOptions& o,
                            const TrainedClassifiers& classifiers) {
  LyingOutcome out;
  std::vector<features::InstanceFeatures> instances;
  std::vector<features::LyingShape> shapes;
  // Departure from a real run (a simulation shortcut, as for hanging): the instances are fresh scenes of the same
  // article on the classification table — laid flat, then dropped from seeded grasp points [Diss §3.3.2.2] — not the
  // item released by the gripper.
  for (int i = 0; i < o.lying_instances; ++i) {
    LyingInstanceView v =
        lay_and_look(garment, i, core::derive_seed(seed, 200 + static_cast<std::uint64_t>(i)), o, false);
    if (i == 0) out.flat_coverage_m2 = v.coverage_m2;
    instances.push_back(std::move(v.features));
    shapes.push_back(std::move(v.shape));
    out.images.push_back(v.color);
  }
  out.prediction = classifiers.lying.predict_instances(instances);
  const auto& names = classifiers.lying.categories();
  auto name = [&](int c) {
    return c >= 0 && c < static_cast<int>(names.size()) ? names[static_cast<std::size_t>(c)] : std::string();
  };
  out.predicted = name(out.prediction.category);
  out.predicted_lch = name(out.prediction.category_lch);
  out.predicted_baseline = name(out.prediction.category_baseline);
  const cls::LcshPrediction pi = classifiers.lying_improved.predict_instances(instances);
  out.improved = name(pi.category);
  out.improved_lch = name(pi.category_lch);
  out.improved_baseline = name(pi.category_baseline);
  std::vector<const features::LyingShape*> seen;
  for (const features::LyingShape& s : shapes)
    if (!s.empty()) seen.push_back(&s);
  if (!seen.empty()) out.outline = classifiers.lying_outline.classify(seen);
  return out;
}

}  // namespace clothsense::demo
