// clothsense.classify: the hanging classifier (silhouettes, 1-NN [Diss §3.3.1, §3.5.1]) and the lying L-C-S-H model
// with its SVM baseline [Diss §3.3.2-3.6]: train, load, save, predict, evaluate.

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>

#include "arrays.hpp"
#include "bindings.hpp"
#include "clothsense/classification/hanging_classifier.hpp"
#include "clothsense/classification/hanging_evaluation.hpp"
#include "clothsense/classification/lying_evaluation.hpp"
#include "clothsense/classification/lying_training.hpp"
#include "clothsense/core/clothing.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/features/low_level.hpp"

namespace clothsense::python {

namespace {

namespace cls = classification;

py::dict rates(const cls::HangingEvaluation::Counts& m) {
  py::dict d;
  double sum = 0;
  for (const auto& [c, r] : m) {
    const double rate = static_cast<double>(r.first) / r.second;
    d[py::str(c)] = rate;
    sum += rate;
  }
  d["mean"] = m.empty() ? 0.0 : sum / static_cast<double>(m.size());
  return d;
}

/// Silhouette features of each view (H x W x 3 uint8 BGR); views without a garment are left out.
std::vector<features::SilhouetteFeatures> hanging_views(const cls::HangingClassifier& model, const std::vector<py::array>& images,
                                                        const py::object& background) {
  Image bg;
  if (!background.is_none()) bg = color_from_numpy(background.cast<py::array>(), "background");
  std::vector<features::SilhouetteFeatures> views;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const Image im = color_from_numpy(images[i], "image " + std::to_string(i));
    features::SilhouetteFeatures f = model.view_features(im.mat, bg.mat);
    if (!f.empty()) views.push_back(std::move(f));
  }
  return views;
}

void bind_hanging(py::module_& m) {
  py::class_<cls::HangingClassifier>(m, "HangingClassifier",
                                     "Hanging garments by silhouettes: Φ = Σ w_i f_i / m_i [Diss Eq. 3.1] with one test "
                                     "of [Diss Table 3.3]; 1-NN for one view, article distance for several.")
      .def_static(
          "train",
          [](const std::string& data, const std::string& preset, const std::string& test, double percentile,
             const std::string& silhouette, double normalise_distance_m) {
            cls::HangingClassifierOptions o = is_diss_preset(preset, "HangingClassifier.train")
                                                  ? cls::HangingClassifierOptions::diss()
                                                  : cls::HangingClassifierOptions{};
            o.view.source = cls::hanging_silhouette_source_from_string(silhouette);
            o.view.normalise_distance_m = normalise_distance_m;
            if (!test.empty()) o.test = test;
            o.percentile = percentile;
            if (auto e = o.validate()) throw Error("HangingClassifier.train", *e);
            py::gil_scoped_release release;
            cls::HangingDataset ds = cls::load_hanging_dataset(data, o.view, interruptible());
            return cls::HangingClassifier(std::move(ds), o, interruptible());
          },
          py::arg("data"), py::kw_only(), py::arg("preset") = "default", py::arg("test") = "",
          py::arg("percentile") = 0.95, py::arg("silhouette") = "background_subtraction",
          py::arg("normalise_distance_m") = 0.0,
          "Train on a labelled hanging dataset folder (index.json, e.g. from clothsense.simulate.dataset('hanging')). "
          "preset='default': the Binary Edges test, the best measured; 'diss': Combo A [Diss §3.5.1]; test= overrides.")
      .def_static("load", &cls::HangingClassifier::load, py::arg("path"), "A model file written by save().")
      .def("save", &cls::HangingClassifier::save, py::arg("path"))
      .def_property_readonly("test", [](const cls::HangingClassifier& c) { return c.options().test; })
      .def_property_readonly("references", [](const cls::HangingClassifier& c) { return c.references().size(); })
      .def(
          "predict",
          [](const cls::HangingClassifier& model, const std::vector<py::array>& images, const py::object& background) {
            const auto views = hanging_views(model, images, background);
            py::dict d;
            if (views.empty()) {
              d["category"] = py::none();
              d["note"] = "no garment found in any view";
              return d;
            }
            const auto a = model.predict_article(views);
            d["category"] = a.category;
            d["nearest_article"] = a.article;
            d["distance"] = a.distance;
            d["category_distances"] = a.category_distances;
            d["views_used"] = views.size();
            return d;
          },
          py::arg("images"), py::arg("background") = py::none(),
          "Category of one article from the colour images of its views (list of H x W x 3 uint8 BGR); one view is "
          "image 1-NN, several the article distance of [Diss §3.5.1].")
      .def(
          "evaluate",
          [](const cls::HangingClassifier& model, const std::string& data) {
            cls::HangingEvaluation e;
            std::size_t views = 0;
            {
              py::gil_scoped_release release;
              const cls::HangingDataset ds = cls::load_hanging_dataset(data, model.options().view, interruptible());
              views = ds.size();
              e = cls::evaluate_hanging(model, ds, interruptible());
            }
            py::dict d;
            d["views"] = views;
            d["articles"] = e.articles;
            d["single_view"] = rates(e.single_view);
            d["multi_view"] = rates(e.multi_view);
            return d;
          },
          py::arg("data"), "Rates per category (and their mean) of image 1-NN and article 1-NN on a dataset folder.");
}

/// The article's instances: each a dict {color, depth, camera, mask[, depth_scale]} (mask: uint8, non-zero on the
/// garment).
std::vector<features::InstanceFeatures> lying_instances(const py::list& instances) {
  std::vector<features::InstanceFeatures> out;
  for (std::size_t i = 0; i < instances.size(); ++i) {
    const py::dict d = instances[i].cast<py::dict>();
    for (const char* k : {"color", "depth", "camera", "mask"})
      if (!d.contains(k)) throw Error("instance " + std::to_string(i), std::string("missing '") + k + "'");
    const double scale = d.contains("depth_scale") ? d["depth_scale"].cast<double>() : 1000.0;
    const Frame f = frame_from(d["color"].cast<py::array>(), d["depth"].cast<py::array>(), camera_from(d["camera"]), scale);
    const Image mask = mask_from_numpy(d["mask"].cast<py::array>(), "instance " + std::to_string(i) + " mask");
    out.push_back(features::compute_instance_features(f.frame, mask.mat > 0));
  }
  return out;
}

py::dict lying_prediction(const cls::LcshModel& m, const cls::LcshPrediction& p) {
  auto name = [&](int c) { return c >= 0 ? py::object(py::str(m.categories()[static_cast<std::size_t>(c)])) : py::object(py::none()); };
  py::dict probs;
  py::list present;
  const auto& names = core::characteristic_names();
  for (int k = 0; k < core::kCharacteristicCount; ++k) {
    probs[py::str(names[static_cast<std::size_t>(k)])] = p.characteristics.probability(k);
    if (p.characteristics.present.test(static_cast<std::size_t>(k))) present.append(names[static_cast<std::size_t>(k)]);
  }
  py::dict d;
  d["category"] = name(p.category);
  d["category_lch"] = name(p.category_lch);
  d["category_baseline"] = name(p.category_baseline);
  d["characteristic_probabilities"] = probs;
  d["characteristics_present"] = present;
  py::dict dist;
  for (std::size_t w = 0; w < m.categories().size(); ++w) {
    const double v = p.distances(static_cast<Eigen::Index>(w));
    dist[py::str(m.categories()[w])] = std::isfinite(v) ? py::object(py::float_(v)) : py::object(py::none());
  }
  d["distances"] = dist;
  return d;
}

py::dict confusion(const std::vector<std::string>& cats, const Eigen::MatrixXd& counts) {
  py::dict d;
  d["mean_tpr"] = cls::mean_tpr(counts);
  d["categories"] = cats;
  d["counts"] = counts;
  d["confusion"] = cls::row_normalised(counts);
  return d;
}

cls::LcshOptions lying_preset(const std::string& preset) {
  return is_diss_preset(preset, "LyingClassifier") ? cls::LcshOptions::diss() : cls::LcshOptions{};
}

void bind_lying(py::module_& m) {
  py::class_<cls::LcshModel>(m, "LyingClassifier",
                             "Lying garments by L-C-S-H [Diss §3.3.2-3.6]: low-level features, 27 characteristic SVMs, "
                             "category means, selection masks; with the one-vs-all SVM baseline.")
      .def_static(
          "train",
          [](const std::string& data, const std::string& feature_set, const std::string& preset, bool grid_search,
             std::uint64_t seed, const std::vector<std::string>& categories, const std::string& cache) {
            const auto set = features::parse_feature_set(feature_set);
            if (!set) throw Error("LyingClassifier.train", "features must be local, global or local+global");
            const cls::LcshOptions o = cls::lying_training_options(lying_preset(preset), *set, seed, grid_search);
            py::gil_scoped_release release;
            const cls::LyingData d = cls::load_lying_data(data, categories, cache, interruptible());
            return cls::train_lying_model(d, cls::lying_categories_of(d.articles, categories), o, interruptible());
          },
          py::arg("data"), py::kw_only(), py::arg("features") = "local+global", py::arg("preset") = "default",
          py::arg("grid_search") = false, py::arg("seed") = 1, py::arg("categories") = std::vector<std::string>{},
          py::arg("cache") = "",
          "Train on every article of a labelled lying dataset folder; preset='default' uses our SVM settings (the best "
          "measured), preset='diss' [Diss]'s (libsvm defaults).")
      .def_static("load", &cls::LcshModel::load, py::arg("path"))
      .def("save", &cls::LcshModel::save, py::arg("path"))
      .def_property_readonly("categories", &cls::LcshModel::categories)
      .def_property_readonly("selection_masks", &cls::LcshModel::selection_masks, "categories x 27, 1 = kept")
      .def(
          "predict",
          [](const cls::LcshModel& m, const py::list& instances) {
            const auto inst = lying_instances(instances);
            if (inst.empty()) throw Error("LyingClassifier.predict", "no instances");
            return lying_prediction(m, m.predict_instances(inst));
          },
          py::arg("instances"),
          "Category of one article from its instances: a list of dicts {color, depth, camera, mask[, depth_scale]}.")
      .def_static(
          "cross_validate",
          [](const std::string& data, int folds, const std::string& feature_set, const std::string& preset,
             std::uint64_t seed) {
            const auto set = features::parse_feature_set(feature_set);
            if (!set) throw Error("LyingClassifier.cross_validate", "features must be local, global or local+global");
            cls::LcshOptions o = cls::lying_training_options(lying_preset(preset), *set, seed, false);
            o.characteristic_svm.probability = false;
            cls::CrossValidationOptions cv;
            cv.folds = folds;
            cv.seed = core::derive_seed(seed, 3);
            cls::LyingCvResult r;
            std::vector<std::string> cats;
            {
              py::gil_scoped_release release;
              const cls::LyingData d = cls::load_lying_data(data, {}, "", interruptible());
              cats = cls::lying_categories_of(d.articles, {});
              const std::vector<int> f = cls::lying_article_folds(d.index, d.articles, cv);
              const auto V = cls::fold_article_vectors(d.articles, d.by_item, f, cv.folds, {}, interruptible());
              r = cls::cross_validate_lying(cats, d.articles, f, V, o, interruptible());
            }
            py::dict out;
            out["folds"] = folds;
            out["articles"] = r.tested_articles;
            out["L-C-S-H"] = confusion(cats, r.confusion_lcsh);
            out["L-C-H"] = confusion(cats, r.confusion_lch);
            out["baseline"] = confusion(cats, r.confusion_baseline);
            return out;
          },
          py::arg("data"), py::kw_only(), py::arg("folds") = 5, py::arg("features") = "local+global",
          py::arg("preset") = "default", py::arg("seed") = 1,
          "Article-disjoint stratified k-fold cross-validation [Diss §3.6.1] on a dataset folder: mean TPR and "
          "confusion of L-C-S-H, L-C-H and the baseline.");
}

}  // namespace

void bind_classification(py::module_ m) {
  bind_hanging(m);
  bind_lying(m);
  m.attr("characteristic_names") = core::characteristic_names();
  m.attr("lying_categories") = core::lying_categories();
}

}  // namespace clothsense::python
