// clothsense classify lying train|eval|predict: the L-C-S-H lying classifier [Diss §3.3.2-3.6]
// (characteristic SVMs, category means, selection masks) and its SVM baseline, on RGB-D frames of
// articles lying on a table.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "clothsense/report/json_matrix.hpp"
#include "clothsense/classification/lcsh_model.hpp"
#include "clothsense/classification/lying_dataset.hpp"
#include "clothsense/classification/lying_evaluation.hpp"
#include "clothsense/classification/lying_training.hpp"
#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/rng.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct LyingTrainArgs {
  std::string data, model, cache, features = "local+global", preset = "default", method = "lcsh";
  std::vector<std::string> categories;
  std::uint64_t seed = 1;
  bool grid_search = false, quiet = false;
  int folds = 5;          // eval without --model
  std::string eval_model;  // eval with --model
  std::string out;         // eval / predict: JSON file instead of stdout
};

/// Training options from the flags: ours (the default) or [Diss]'s (--preset diss), with --grid-search.
classification::LcshOptions lcsh_options(const LyingTrainArgs& a) {
  const auto set = features::parse_feature_set(a.features);
  if (!set) throw Error("--features", "expected local, global or local+global, got '" + a.features + "'");
  using classification::LcshOptions;
  return classification::lying_training_options(a.preset == "diss" ? LcshOptions::diss() : LcshOptions{}, *set,
                                                a.seed, a.grid_search);
}

json scores_json(const std::vector<std::string>& categories, const Eigen::MatrixXd& counts) {
  return {{"mean_tpr", classification::mean_tpr(counts)},
          {"categories", categories},
          {"confusion", report::matrix_json(classification::row_normalised(counts))},
          {"counts", report::matrix_json(counts)}};
}

json prediction_json(const classification::LcshModel& m, const classification::LcshPrediction& p) {
  auto name = [&](int c) { return c >= 0 ? json(m.categories()[static_cast<std::size_t>(c)]) : json(nullptr); };
  json probs, present = json::array();
  const auto& names = core::characteristic_names();
  for (int k = 0; k < core::kCharacteristicCount; ++k) {
    probs[names[static_cast<std::size_t>(k)]] = p.characteristics.probability(k);
    if (p.characteristics.present.test(static_cast<std::size_t>(k))) present.push_back(names[static_cast<std::size_t>(k)]);
  }
  json j = {{"category", name(p.category)},
            {"category_lch", name(p.category_lch)},
            {"category_baseline", name(p.category_baseline)},
            {"characteristic_probabilities", probs},
            {"characteristics_present", present}};
  json d;
  for (std::size_t w = 0; w < m.categories().size(); ++w)
    d[m.categories()[w]] = std::isfinite(p.distances(static_cast<Eigen::Index>(w))) ? json(p.distances(static_cast<Eigen::Index>(w))) : json(nullptr);
  j["distances"] = d;
  return j;
}

void emit(const json& j, const std::string& out) {
  if (out.empty()) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    core::write_text_file(out, j.dump(2) + "\n");
    std::printf("wrote %s\n", out.c_str());
  }
}

void add_training_flags(CLI::App* sub, LyingTrainArgs& a) {
  sub->add_option("--data", a.data, "labelled lying dataset folder (index.json, e.g. from 'clothsense simulate lying')")
      ->required();
  sub->add_option("--categories", a.categories,
                  "lying categories to use (shirt cloth pants shorts dress socks jacket); default: all present");
  sub->add_option("--cache", a.cache, "folder to cache per-instance low-level features in (reused on later runs)");
  add_seed_option(sub, a.seed, "seed of the SVMs' inner folds (and of the cross-validation in eval)");
  sub->add_flag("--quiet", a.quiet, "no progress bar");
}

void add_model_flags(CLI::App* sub, LyingTrainArgs& a) {
  sub->add_option("--features", a.features, "feature set: local (SIFT+FPFH words), global (CH, HLL, TPFH, boundary) "
                                             "or local+global [Diss 3.3.4.4] (default)");
  add_preset_option(sub, a.preset,
                    "our SVM settings, the best measured: gamma = 1/(d * variance), class-balanced C; diss: libsvm's "
                    "defaults, gamma = 1/d and one C [Diss §3.6.1]");
  sub->add_flag("--grid-search", a.grid_search, "choose each SVM's C and gamma by inner cross-validation (ours, slow)");
  sub->add_option("--method", a.method,
                  "lcsh: [Diss]'s L-C-S-H and its SVM baseline on the low-level features (default); outline: the outline "
                  "SVM (ours: each instance's turned outline, inner edges and size; the best measured in experiment "
                  "lying; --features, --preset and --grid-search do not apply)")
      ->check(CLI::IsMember({"lcsh", "outline"}));
}

// ---- the outline SVM (--method outline) ----------------------------------------------------------------

json outline_prediction_json(const classification::LyingShapeClassifier& m,
                             const std::vector<const features::LyingShape*>& instances) {
  json scores;
  const std::vector<double> s = m.article_scores(instances);
  for (std::size_t c = 0; c < s.size(); ++c) scores[m.categories()[c]] = s[c];
  return {{"category", m.classify(instances)}, {"method", "outline"}, {"log_probability_sums", scores}};
}

int run_train_outline(const LyingTrainArgs& a) {
  const core::ProgressFn progress = progress_bar(a.quiet);
  const classification::LyingOutlineData d = classification::load_lying_outlines(a.data, a.categories, progress);
  const std::vector<std::string> cats = classification::lying_categories_of(d.articles, a.categories);
  classification::LyingShapeOptions o;
  o.seed = core::derive_seed(a.seed, 92);
  const classification::LyingShapeClassifier m = classification::train_lying_outline_model(d, cats, o, progress);
  m.save(a.model);
  end_progress();
  std::printf("trained the outline SVM on %zu articles of %zu categories\nwrote %s\n", d.articles.size(), cats.size(),
              a.model.c_str());
  return 0;
}

/// Scores a trained outline model on every article of a dataset.
json eval_outline_model(const LyingTrainArgs& a, const core::ProgressFn& progress) {
  const classification::LyingShapeClassifier m = classification::LyingShapeClassifier::load(a.eval_model);
  const classification::LyingOutlineData d = classification::load_lying_outlines(a.data, m.categories(), progress);
  const std::size_t K = m.categories().size();
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(K), static_cast<Eigen::Index>(K));
  for (std::size_t art = 0; art < d.articles.size(); ++art) {
    const auto at = [&](const std::string& name) {
      return std::find(m.categories().begin(), m.categories().end(), name) - m.categories().begin();
    };
    c(at(d.articles[art].category), at(m.classify(d.instances(art)))) += 1;
  }
  return {{"mode", "model"}, {"method", "outline"}, {"model", a.eval_model}, {"articles", d.articles.size()},
          {"outline", scores_json(m.categories(), c)}};
}

/// Article-disjoint stratified k-fold cross-validation of the outline SVM (the folds of the L-C-S-H evaluation).
json eval_outline_cross_validated(const LyingTrainArgs& a, const core::ProgressFn& progress) {
  const classification::LyingOutlineData d = classification::load_lying_outlines(a.data, a.categories, progress);
  const std::vector<std::string> cats = classification::lying_categories_of(d.articles, a.categories);
  classification::CrossValidationOptions cv;
  cv.folds = a.folds;
  cv.seed = core::derive_seed(a.seed, 3);
  const std::vector<int> folds = classification::lying_article_folds(d.index, d.articles, cv);
  const auto at = [&](const std::string& name) { return std::find(cats.begin(), cats.end(), name) - cats.begin(); };
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(cats.size()), static_cast<Eigen::Index>(cats.size()));
  int tested = 0;
  for (int f = 0; f < cv.folds; ++f) {
    classification::LyingOutlineData train;
    for (std::size_t art = 0; art < d.articles.size(); ++art)
      if (folds[art] != f) {
        train.articles.push_back(d.articles[art]);
        train.shapes.push_back(d.shapes[art]);
      }
    classification::LyingShapeOptions o;
    o.seed = core::derive_seed(a.seed, 92);
    const auto m = classification::train_lying_outline_model(train, cats, o);
    for (std::size_t art = 0; art < d.articles.size(); ++art)
      if (folds[art] == f && at(d.articles[art].category) < static_cast<long>(cats.size())) {
        c(at(d.articles[art].category), at(m.classify(d.instances(art)))) += 1;
        ++tested;
      }
  }
  return {{"mode", "cross_validation"}, {"method", "outline"}, {"folds", cv.folds}, {"articles", tested},
          {"outline", scores_json(cats, c)}};
}

int run_train(const LyingTrainArgs& a) {
  if (a.method == "outline") return run_train_outline(a);
  const core::ProgressFn progress = progress_bar(a.quiet);
  const classification::LyingData d = classification::load_lying_data(a.data, a.categories, a.cache, progress);
  const std::vector<std::string> cats = classification::lying_categories_of(d.articles, a.categories);
  const classification::LcshModel m = classification::train_lying_model(d, cats, lcsh_options(a), progress);
  m.save(a.model);
  end_progress();
  std::printf("trained on %zu articles of %zu categories (%s features)\n", d.articles.size(), cats.size(),
              a.features.c_str());
  for (std::size_t w = 0; w < cats.size(); ++w)
    std::printf("  %-7s selection mask keeps %d of 27 characteristics\n", cats[w].c_str(),
                static_cast<int>(m.selection_masks().row(static_cast<Eigen::Index>(w)).sum()));
  std::printf("wrote %s\n", a.model.c_str());
  return 0;
}

/// Scores a trained model on every article of a dataset.
json eval_model(const LyingTrainArgs& a, const core::ProgressFn& progress) {
  const auto& names = core::characteristic_names();
  const classification::LcshModel m = classification::LcshModel::load(a.eval_model);
  const classification::LyingData d = classification::load_lying_data(a.data, m.categories(), a.cache, progress);
  const std::size_t K = m.categories().size();
  Eigen::MatrixXd cb = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(K), static_cast<Eigen::Index>(K));
  Eigen::MatrixXd cl = cb, cs = cb;
  std::vector<int> correct(core::kCharacteristicCount, 0);
  for (const auto& art : d.articles) {
    std::vector<features::InstanceFeatures> inst;
    for (const auto* f : d.instances(art)) inst.push_back(*f);
    const classification::LcshPrediction p = m.predict_instances(inst);
    const int t = static_cast<int>(std::find(m.categories().begin(), m.categories().end(), art.category) -
                                   m.categories().begin());
    cs(t, p.category) += 1;
    cl(t, p.category_lch) += 1;
    if (p.category_baseline >= 0) cb(t, p.category_baseline) += 1;
    for (int k = 0; k < core::kCharacteristicCount; ++k)
      correct[static_cast<std::size_t>(k)] += p.characteristics.present.test(static_cast<std::size_t>(k)) ==
                                              art.characteristics.test(static_cast<std::size_t>(k));
  }
  json out = {{"mode", "model"}, {"model", a.eval_model}, {"articles", d.articles.size()},
              {"L-C-S-H", scores_json(m.categories(), cs)}, {"L-C-H", scores_json(m.categories(), cl)}};
  if (m.baseline()) out["baseline"] = scores_json(m.categories(), cb);
  for (int k = 0; k < core::kCharacteristicCount; ++k)
    out["characteristic_accuracy"][names[static_cast<std::size_t>(k)]] =
        static_cast<double>(correct[static_cast<std::size_t>(k)]) / static_cast<double>(d.articles.size());
  return out;
}

/// Article-disjoint stratified k-fold cross-validation [Diss 3.6.1], codebooks per fold from its training articles.
json eval_cross_validated(const LyingTrainArgs& a, const core::ProgressFn& progress) {
  const auto& names = core::characteristic_names();
  const classification::LyingData d = classification::load_lying_data(a.data, a.categories, a.cache, progress);
  const std::vector<std::string> cats = classification::lying_categories_of(d.articles, a.categories);
  classification::CrossValidationOptions cv;
  cv.folds = a.folds;
  cv.seed = core::derive_seed(a.seed, 3);
  const std::vector<int> folds = classification::lying_article_folds(d.index, d.articles, cv);
  const std::vector<Eigen::MatrixXd> V = classification::fold_article_vectors(d.articles, d.by_item, folds, cv.folds, {}, progress);
  classification::LcshOptions o = lcsh_options(a);
  o.characteristic_svm.probability = false;
  const classification::LyingCvResult r = classification::cross_validate_lying(cats, d.articles, folds, V, o, progress);
  json out = {{"mode", "cross_validation"}, {"folds", cv.folds}, {"articles", r.tested_articles},
              {"features", a.features},
              {"L-C-S-H", scores_json(cats, r.confusion_lcsh)}, {"L-C-H", scores_json(cats, r.confusion_lch)},
              {"baseline", scores_json(cats, r.confusion_baseline)}};
  for (int k = 0; k < core::kCharacteristicCount; ++k)
    out["characteristic_accuracy"][names[static_cast<std::size_t>(k)]] =
        r.tested_articles ? static_cast<double>(r.characteristic_correct[static_cast<std::size_t>(k)]) / r.tested_articles
                          : 0.0;
  return out;
}

int run_eval(const LyingTrainArgs& a) {
  const core::ProgressFn progress = progress_bar(a.quiet);
  const json out = !a.eval_model.empty()
                       ? (classification::LyingShapeClassifier::is_model_file(a.eval_model) ? eval_outline_model(a, progress)
                                                                                             : eval_model(a, progress))
                       : (a.method == "outline" ? eval_outline_cross_validated(a, progress)
                                                : eval_cross_validated(a, progress));
  end_progress();
  emit(out, a.out);
  return 0;
}

/// compute(frame, mask) of every instance in a folder of one article's frames (NNNNNN.color.png, ...) and masks
/// (NNNNNN.mask.png). Throws clothsense::Error when the folder holds no frame.
template <typename Compute>
auto per_instance(const std::string& article_dir, Compute compute) {
  core::FrameSequence seq(article_dir);
  if (seq.size() == 0) throw Error(article_dir, "no frames");
  std::vector<decltype(compute(core::RgbdFrame(), cv::Mat()))> out;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const core::RgbdFrame frame = seq.read(i);
    const std::string mask_path = (fs::path(article_dir) / (core::frame_stem(seq.frame_number(i)) + ".mask.png")).string();
    out.push_back(compute(frame, classification::read_article_mask(mask_path, frame.color.size())));
  }
  return out;
}

/// One article from a folder of its frames and masks.
json predict_article_folder(const classification::LcshModel& m, const std::string& article_dir) {
  const std::vector<features::InstanceFeatures> inst =
      per_instance(article_dir, [](const core::RgbdFrame& f, const cv::Mat& mask) {
        return features::compute_instance_features(f, mask);
      });
  json out = prediction_json(m, m.predict_instances(inst));
  out["instances"] = inst.size();
  return out;
}

/// The same with an outline model.
json predict_outline(const LyingTrainArgs& a, const std::string& article_dir) {
  const classification::LyingShapeClassifier m = classification::LyingShapeClassifier::load(a.eval_model);
  if (fs::exists(fs::path(article_dir) / "index.json")) {
    const classification::LyingOutlineData d = classification::load_lying_outlines(article_dir, {}, {});
    json out = json::array();
    for (std::size_t art = 0; art < d.articles.size(); ++art) {
      const auto inst = d.instances(art);
      if (inst.empty()) throw Error(article_dir, "article " + std::to_string(d.articles[art].article) + " has no instance with a mask");
      json j = outline_prediction_json(m, inst);
      j["article"] = d.articles[art].article;
      j["true_category"] = d.articles[art].category;
      out.push_back(j);
    }
    return out;
  }
  const std::vector<features::LyingShape> shapes =
      per_instance(article_dir, [](const core::RgbdFrame& f, const cv::Mat& mask) { return features::lying_shape(f, mask); });
  std::vector<const features::LyingShape*> inst;
  for (const auto& sh : shapes)
    if (!sh.empty()) inst.push_back(&sh);
  if (inst.empty()) throw Error(article_dir, "no frame's mask holds the article");
  json out = outline_prediction_json(m, inst);
  out["instances"] = inst.size();
  return out;
}

int run_predict(const LyingTrainArgs& a, const std::string& article_dir) {
  if (classification::LyingShapeClassifier::is_model_file(a.eval_model)) {
    emit(predict_outline(a, article_dir), a.out);
    return 0;
  }
  const classification::LcshModel m = classification::LcshModel::load(a.eval_model);
  json out;
  if (fs::exists(fs::path(article_dir) / "index.json")) {
    const classification::LyingData d = classification::load_lying_data(article_dir, {}, "", {});
    out = json::array();
    for (const auto& art : d.articles) {
      std::vector<features::InstanceFeatures> inst;
      for (const auto* f : d.instances(art)) inst.push_back(*f);
      json j = prediction_json(m, m.predict_instances(inst));
      j["article"] = art.article;
      j["true_category"] = art.category;
      out.push_back(j);
    }
  } else {
    out = predict_article_folder(m, article_dir);
  }
  emit(out, a.out);
  return 0;
}

Command register_train(CLI::App& lying) {
  auto a = std::make_shared<LyingTrainArgs>();
  CLI::App* sub = lying.add_subcommand(
      "train",
      "Train on every article of a labelled lying dataset and save the model (codebooks, 27 characteristic SVMs,\n"
      "category means, selection masks, baseline SVMs) as one JSON file; with --method outline, the outline SVM.");
  add_training_flags(sub, *a);
  add_model_flags(sub, *a);
  sub->add_option("--model", a->model, "model file to write")->required();
  return {sub, [a]() -> int { return run_train(*a); }};
}

Command register_eval(CLI::App& lying) {
  auto a = std::make_shared<LyingTrainArgs>();
  CLI::App* sub = lying.add_subcommand(
      "eval",
      "Evaluate on a labelled lying dataset: with --model, score that model on every article; without, run\n"
      "article-disjoint stratified k-fold cross-validation [Diss 3.6.1] (codebooks per fold from its training\n"
      "articles). Prints JSON: mean TPR and row-normalised confusion of L-C-S-H, L-C-H and the baseline, and\n"
      "per-characteristic accuracy.");
  add_training_flags(sub, *a);
  add_model_flags(sub, *a);
  sub->add_option("--model", a->eval_model, "trained model to score (default: cross-validate instead)");
  sub->add_option("--folds", a->folds, "cross-validation folds (without --model)")->check(CLI::Range(2, 100));
  sub->add_option("--out", a->out, "write the JSON to this file instead of stdout");
  return {sub, [a]() -> int { return run_eval(*a); }};
}

Command register_predict(CLI::App& lying) {
  auto a = std::make_shared<LyingTrainArgs>();
  auto article_dir = std::make_shared<std::string>();
  CLI::App* sub = lying.add_subcommand(
      "predict",
      "Classify one article from its instances: ARTICLE_DIR holds frames (NNNNNN.color.png, NNNNNN.depth.png,\n"
      "camera.json) with masks NNNNNN.mask.png (instance ids; garment ids 1..249 of the simulated datasets, else\n"
      "any non-zero pixel), each frame one instance of the same article; or ARTICLE_DIR is a labelled dataset\n"
      "(index.json) and every article in it is classified. Prints JSON: the L-C-S-H category, the L-C-H and\n"
      "baseline categories, each characteristic's probability and the distances to the category means (an outline\n"
      "model: its category and each category's summed log-probability).");
  sub->add_option("--model", a->eval_model, "trained model file (from 'classify lying train', either method)")->required();
  sub->add_option("article_dir", *article_dir, "folder of one article's frames + masks, or a dataset folder")->required();
  sub->add_option("--out", a->out, "write the JSON to this file instead of stdout");
  return {sub, [a, article_dir]() -> int { return run_predict(*a, *article_dir); }};
}

}  // namespace

std::vector<Command> register_classify_lying(CLI::App& app) {
  CLI::App& lying = *group_command(app, "classify")
                         .add_subcommand("lying",
                                         "Lying clothing [Diss 3.3.2-3.6]: L-C-S-H (characteristic SVMs, category means,\n"
                                         "selection masks) and the one-vs-all SVM baseline on overhead RGB-D frames.");
  lying.require_subcommand(1);
  return {register_train(lying), register_eval(lying), register_predict(lying)};
}

}  // namespace clothsense::app
