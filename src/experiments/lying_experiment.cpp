#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

#include "clothsense/classification/lying_dataset.hpp"
#include "clothsense/classification/lying_evaluation.hpp"
#include "clothsense/classification/lying_shape_classifier.hpp"
#include "clothsense/classification/lying_training.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/experiments/lying.hpp"
#include "clothsense/report/json_matrix.hpp"
#include "clothsense/report/plot.hpp"
#include "clothsense/report/statistics.hpp"
#include "clothsense/simulation/datasets.hpp"

namespace clothsense::experiments {

using namespace clothsense::report;  // Report, markdown_table, percent, fixed, plots, statistics

namespace {

using classification::LcshOptions;
using classification::LyingCvResult;
using features::FeatureSet;
using nlohmann::json;

struct CategorySet {
  std::string key;
  std::vector<std::string> categories;
};

/// [Diss Table 6.1]: (A) shirts, socks, dresses; (B) = A + cloths; (C) = B + pants, shorts,
/// jackets. Category order as [Diss Tables 3.4 and 3.5] print them.
const std::vector<CategorySet>& category_sets() {
  static const std::vector<CategorySet> s = {
      {"3", {"shirt", "dress", "socks"}},
      {"4", {"shirt", "cloth", "dress", "socks"}},
      {"7", {"shirt", "cloth", "pants", "shorts", "dress", "socks", "jacket"}},
  };
  return s;
}

const std::vector<FeatureSet>& feature_sets() {
  static const std::vector<FeatureSet> f = {FeatureSet::kLocal, FeatureSet::kGlobal, FeatureSet::kLocalAndGlobal};
  return f;
}

const std::vector<std::string>& methods() {
  static const std::vector<std::string> m = {"baseline", "L-C-H", "L-C-S-H"};
  return m;
}

/// [Diss Table 6.1] average TPR (percent in the table, fractions here).
json diss_table_6_1() {
  auto row = [](double l, double g, double lg) {
    return json{{"local", l / 100}, {"global", g / 100}, {"local+global", lg / 100}};
  };
  return {
      {"baseline", {{"3", row(61.73, 34.37, 31.52)}, {"4", row(46.3, 38.28, 19.22)}, {"7", row(26.46, 22.81, 13.03)}}},
      {"L-C-S-H", {{"3", row(90.06, 62.45, 57.52)}, {"4", row(67.54, 46.84, 43.13)}, {"7", row(38.60, 26.77, 27.99)}}}};
}

/// [Diss Tables 3.6, 3.7] L-C-H average TPR (3 and 7 categories; 4 is not reported). Table 3.6's
/// global value is printed garbled ("05.100"); 25.10 is the mean of its rows' diagonal
/// (15.29 + 60.00 + 0.00) / 3.
json diss_lch() {
  auto row = [](double l, double g, double lg) {
    return json{{"local", l / 100}, {"global", g / 100}, {"local+global", lg / 100}};
  };
  return {{"3", row(36.76, 25.10, 33.73)}, {"7", row(14.45, 11.73, 14.45)}};
}

/// The size of the full (or reduced) dataset: --articles / --instances (0 = [Diss]'s size).
struct LyingSize {
  int articles = 0, instances = 0;
  /// Where the dataset is cached: "lying", or "lying-<articles>x<instances>".
  std::string kind() const {
    return articles == 0 && instances == 0 ? std::string("lying")
                                           : "lying-" + std::to_string(articles) + "x" + std::to_string(instances);
  }
};

LyingSize lying_size(const LyingExperimentOptions& options) {
  return {options.articles.value_or(0), options.instances.value_or(0)};
}

/// The lying dataset: full = one generator run of [Diss Table 3.1]'s 202 articles × 5; quick =
/// three quick runs of 7 articles (one per category) × 2 instances, so 3 articles per category.
core::DatasetIndex lying_dataset(const ExperimentContext& ctx, const LyingExperimentOptions& options, json& config) {
  simulation::DatasetOptions o;
  o.progress = ctx.progress;
  o.pool = ctx.pool;
  o.shard_index = ctx.shard_index;
  o.shard_count = ctx.shard_count;
  if (!ctx.quick) {
    // --articles / --instances: a reduced dataset (0 = [Diss]'s size), cached in a folder of its own.
    const LyingSize size = lying_size(options);
    o.count = size.articles;
    o.instances = size.instances;
    o.out_dir = data_dir(ctx, size.kind());
    o.seed = ctx.seed;
    config["dataset"] = {{"generator", "lying"},
                         {"seed", o.seed},
                         {"quick", false},
                         {"count", o.count == 0 ? json("default (202)") : json(o.count)},
                         {"instances", o.instances == 0 ? json("default (5)") : json(o.instances)}};
    core::DatasetIndex index = simulation::generate_lying_dataset(o);
    return index;
  }
  core::DatasetIndex all;
  all.kind = "lying";
  all.seed = ctx.seed;
  all.quick = true;
  json parts = json::array();
  for (int part = 0; part < 3; ++part) {
    o.out_dir = data_dir(ctx, "lying_quick") + "/part" + std::to_string(part);
    o.seed = core::derive_seed(ctx.seed, static_cast<std::uint64_t>(part));
    o.quick = true;
    o.count = 7;  // one article per category
    const core::DatasetIndex index = simulation::generate_lying_dataset(o);
    for (core::DatasetItem item : index.items) {
      item.id = "p" + std::to_string(part) + "_" + item.id;
      item.article += 100000 * part;  // article ids unique over the three parts
      all.items.push_back(std::move(item));
    }
    parts.push_back({{"seed", o.seed}, {"count", 7}, {"quick", true}});
  }
  config["dataset"] = {{"generator", "lying"}, {"parts", parts}};
  return all;
}

// Beyond [Diss]: the training set's base seed is core::derive_seed(seed, this), so none of its articles is one of
// the protocol's.
constexpr std::uint64_t kTrainingSetSeedTag = 0x7472'61696e;  // "train"

/// Beyond [Diss]: the training set of other articles for the outline classifier, the seven categories in equal
/// numbers (DIR/data/lying-train-<articles>x<instances>), generated or reused (this run's share when sharded); an
/// empty index when --train-articles is 0.
core::DatasetIndex lying_training_set(const ExperimentContext& ctx, const LyingExperimentOptions& options, json& config) {
  const int articles = options.train_articles.value_or(ctx.quick ? 14 : 140);
  const int instances = options.train_instances.value_or(ctx.quick ? 1 : 2);
  if (articles == 0) return {};
  simulation::DatasetOptions o;
  o.count = articles;
  o.instances = instances;
  o.balanced_categories = true;
  o.out_dir = std::filesystem::absolute(
                  data_dir(ctx, "lying-train-" + std::to_string(articles) + "x" + std::to_string(instances)))
                  .string();
  o.seed = core::derive_seed(ctx.seed, kTrainingSetSeedTag);
  o.quick = ctx.quick;
  o.progress = ctx.progress;
  o.pool = ctx.pool;
  o.shard_index = ctx.shard_index;
  o.shard_count = ctx.shard_count;
  config["training_set"] = {{"generator", "lying"}, {"seed", o.seed}, {"quick", o.quick}, {"articles", articles},
                            {"instances", instances}, {"balanced_categories", true}};
  core::DatasetIndex index = simulation::generate_lying_dataset(o);
  if (!ctx.sharded() && !std::filesystem::exists(std::filesystem::path(o.out_dir) / "index.json"))
    throw Error("experiment lying", "the training set at " + o.out_dir + " is incomplete (" +
                                        std::to_string(index.items.size()) + " items)");
  return index;
}

const Eigen::MatrixXd& confusion_of(const LyingCvResult& r, const std::string& method) {
  if (method == "baseline") return r.confusion_baseline;
  if (method == "L-C-H") return r.confusion_lch;
  return r.confusion_lcsh;
}

/// A preset as the experiment trains it: on `fs`, the SVMs' folds seeded from `seed`, and no probabilities at the C
/// level, which uses the sign only [Diss §3.6.1].
LcshOptions experiment_options(LcshOptions preset, FeatureSet fs, std::uint64_t seed) {
  LcshOptions o = classification::lying_training_options(std::move(preset), fs, seed, false);
  o.characteristic_svm.probability = false;
  return o;
}

/// [Diss]'s settings: libsvm defaults (C = 1, gamma = 1/num_features), selection by backward
/// elimination on the training predictions, means from ground truth.
LcshOptions diss_options(FeatureSet fs, std::uint64_t seed) {
  return experiment_options(LcshOptions::diss(), fs, seed);
}

/// Ours (*), the defaults (`classify lying` without --preset diss): unit-free gamma = 1/(d var) and class-balanced
/// C, for both SVM kinds; the rest as [Diss].
LcshOptions improved_options(FeatureSet fs, std::uint64_t seed) { return experiment_options(LcshOptions{}, fs, seed); }

/// Ours (**): as (*), and the selection masks searched on inner cross-validated C outputs of the
/// training articles instead of the C level's outputs on its own training set. Only L-C-S-H changes.
LcshOptions improved_selection_options(FeatureSet fs, std::uint64_t seed) {
  LcshOptions o = improved_options(fs, seed);
  o.selection_input = classification::SelectionInput::kCrossValidatedPredictions;
  o.train_baseline = false;
  return o;
}

struct Variant {
  std::string suffix;  ///< "" = [Diss]'s settings
  LcshOptions (*options)(FeatureSet, std::uint64_t);
  std::vector<std::string> methods;  ///< recorded
};
const std::vector<Variant>& variants() {
  static const std::vector<Variant> v = {{"", &diss_options, {"baseline", "L-C-H", "L-C-S-H"}},
                                         {"*", &improved_options, {"baseline", "L-C-H", "L-C-S-H"}},
                                         {"**", &improved_selection_options, {"L-C-S-H"}}};
  return v;
}

/// The data of a run: the articles, their folds, and the article vectors of every fold.
struct LyingData {
  core::DatasetIndex index;
  std::vector<classification::LyingArticle> articles;
  std::map<std::string, int> per_category;
  std::size_t instances = 0;
  classification::CrossValidationOptions cv;  // [Diss §3.6.1] 5 folds
  std::vector<int> folds;
  features::ArticleFeatureOptions article_options;
  std::vector<Eigen::MatrixXd> fold_vectors;
};

/// Stage timings: add_timing(name, time since the previous stage ended).
struct StageClock {
  Report& report;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  void done(const std::string& name) {
    report.add_timing(name, seconds_since(start));
    start = std::chrono::steady_clock::now();
  }
};

LyingData prepare_data(const ExperimentContext& ctx, const LyingExperimentOptions& options, Report& report,
                       StageClock& clock) {
  LyingData d;
  d.index = lying_dataset(ctx, options, report.config);
  clock.done("dataset");
  d.articles = classification::group_lying_articles(d.index);
  for (const auto& a : d.articles) {
    ++d.per_category[a.category];
    d.instances += a.items.size();
  }
  for (const std::string& c : core::lying_categories())
    if (!d.per_category.count(c)) throw Error("experiment lying", "the dataset has no " + c + " article");
  d.cv.seed = core::derive_seed(ctx.seed, 3);
  d.folds = classification::lying_article_folds(d.index, d.articles, d.cv);

  std::vector<int> items;
  for (const auto& a : d.articles) items.insert(items.end(), a.items.begin(), a.items.end());
  const features::InstanceFeatureOptions instance_options;
  const std::string feature_cache =
      data_dir(ctx, ctx.quick ? "lying_quick_features" : lying_size(options).kind() + "_features");
  const std::vector<features::InstanceFeatures> feats =
      classification::lying_instance_features(d.index, items, instance_options, feature_cache, ctx.progress, ctx.pool);
  std::vector<const features::InstanceFeatures*> by_item(d.index.items.size(), nullptr);
  for (std::size_t k = 0; k < items.size(); ++k) by_item[static_cast<std::size_t>(items[k])] = &feats[k];
  clock.done("instance_features");

  if (ctx.quick) {
    // Quick only: smaller k-means fits so CI stays fast (the full run uses the defaults).
    for (features::CodebookOptions* c : {&d.article_options.sift_codebook, &d.article_options.fpfh_codebook}) {
      c->max_training_descriptors = 10000;
      c->max_iterations = 20;
    }
  }
  // Departure from [Diss §3.3.4.3] (which names no folds): one pair of codebooks per fold, fitted
  // on that fold's training articles of all seven categories and shared by the three category
  // sets; no test article of any set is ever in it.
  d.fold_vectors =
      classification::fold_article_vectors(d.articles, by_item, d.folds, d.cv.folds, d.article_options, ctx.progress);
  clock.done("codebooks_and_article_vectors");
  return d;
}

/// Every cell of the cross-validation: method (+ variant suffix) x category set x feature set.
struct CvTables {
  json summary, improved, confusion, improved_confusion, intervals;
  std::map<std::string, LyingCvResult> seven;  // feature set -> 7-category result (characteristics)
  LyingCvResult seven_lg_improved;             // the same with our settings (*), local+global
  LyingCvResult three_lg, three_lg_cv;         // Fig. 3.25 ([Diss]'s and the ** selection input)
};

CvTables cross_validate_all(const ExperimentContext& ctx, const LyingData& d) {
  struct Cell {
    const CategorySet* set;
    FeatureSet fs;
    std::size_t variant;
  };
  std::vector<Cell> cells;
  for (const CategorySet& set : category_sets())
    for (FeatureSet fs : feature_sets())
      for (std::size_t variant = 0; variant < variants().size(); ++variant) cells.push_back({&set, fs, variant});
  // The cells in parallel (each trains its own SVMs from its own seeds), combined in cell order.
  std::vector<LyingCvResult> results(cells.size());
  core::report(ctx.progress, "lying cross-validation", 0, cells.size());
  core::parallel_for(
      ctx.pool, cells.size(),
      [&](std::size_t k) {
        const LcshOptions o = variants()[cells[k].variant].options(cells[k].fs, ctx.seed);
        results[k] = classification::cross_validate_lying(cells[k].set->categories, d.articles, d.folds, d.fold_vectors, o);
      },
      [&](std::size_t done) { core::report(ctx.progress, "lying cross-validation", done, cells.size()); });
  CvTables t;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const CategorySet& set = *cells[k].set;
    const FeatureSet fs = cells[k].fs;
    const std::size_t variant = cells[k].variant;
    const std::string fname = features::feature_set_name(fs);
    const Variant& v = variants()[variant];
    const LyingCvResult& r = results[k];
    for (const std::string& m : v.methods) {
      const Eigen::MatrixXd& c = confusion_of(r, m);
      const std::string key = m + v.suffix;
      (variant == 0 ? t.summary : t.improved)[key][set.key][fname] = classification::mean_tpr(c);
      // Beyond [Diss]: 95% interval of the mean TPR, bootstrap over test articles within categories.
      const Interval iv = bootstrap_rate_interval(clusters_from_confusion(c), core::derive_seed(ctx.seed, 91));
      t.intervals[key][set.key][fname] = {iv.low, iv.high};
      (variant == 0 ? t.confusion : t.improved_confusion)[key][set.key][fname] = {
          {"categories", set.categories},
          {"matrix", matrix_json(classification::row_normalised(c))},
          {"counts", matrix_json(c)}};
    }
    if (variant == 0 && set.key == "7") t.seven[fname] = r;
    if (v.suffix == "*" && set.key == "7" && fs == FeatureSet::kLocalAndGlobal) t.seven_lg_improved = r;
    if (variant == 0 && set.key == "3" && fs == FeatureSet::kLocalAndGlobal) t.three_lg = r;
    if (v.suffix == "**" && set.key == "3" && fs == FeatureSet::kLocalAndGlobal) t.three_lg_cv = r;
  }
  return t;
}

// ---- Beyond [Diss]: the outline classifier ---------------------------------------------------------

/// features::lying_shape of every instance of `articles`, per item of `index` (empty for other items).
std::vector<features::LyingShape> instance_shapes(const ExperimentContext& ctx, const core::DatasetIndex& index,
                                                  const std::vector<classification::LyingArticle>& articles) {
  std::vector<int> items;
  for (const auto& a : articles) items.insert(items.end(), a.items.begin(), a.items.end());
  std::vector<features::LyingShape> shapes(index.items.size());
  core::report(ctx.progress, "lying outlines", 0, items.size());
  core::parallel_for(
      ctx.pool, items.size(),
      [&](std::size_t k) {
        const auto i = static_cast<std::size_t>(items[k]);
        const classification::LyingInstance in = classification::read_lying_instance(index.items[i]);
        shapes[i] = features::lying_shape(in.frame, in.mask);
      },
      [&](std::size_t done) { core::report(ctx.progress, "lying outlines", done, items.size()); });
  return shapes;
}

struct ShapeTables {
  json summary, intervals, confusion;  ///< per category set
  std::vector<int> said_7;             ///< per article: its predicted category's index among the 7 (-1: untested)
  json to_json() const { return {{"summary", summary}, {"mean_tpr_interval_95", intervals}, {"confusion", confusion}}; }
};

/// The training set's instances: shapes, categories, characteristics and article (0, 1, ... in the set's article
/// order), index-aligned.
struct ShapeSet {
  std::vector<features::LyingShape> shapes;
  std::vector<std::string> categories;
  std::vector<core::Characteristics> characteristics;
  std::vector<int> article;
  int articles = 0;
  bool empty() const { return shapes.empty(); }
};

ShapeSet training_set_shapes(const ExperimentContext& ctx, const core::DatasetIndex& index) {
  ShapeSet set;
  if (index.items.empty()) return set;
  const std::vector<classification::LyingArticle> articles = classification::group_lying_articles(index);
  std::vector<features::LyingShape> by_item = instance_shapes(ctx, index, articles);
  for (const auto& a : articles) {
    for (int i : a.items) {
      set.shapes.push_back(std::move(by_item[static_cast<std::size_t>(i)]));
      set.categories.push_back(a.category);
      set.characteristics.push_back(a.characteristics);
      set.article.push_back(set.articles);
    }
    ++set.articles;
  }
  return set;
}

/// The outline classifier cross-validated on the lying experiment's folds, for every category set: fold f's
/// classifier is trained on the instances of the set's articles outside f, and on those of `extra` (the training
/// set of other articles) in the set's categories.
ShapeTables shape_cross_validation(const ExperimentContext& ctx, const LyingData& d,
                                   const std::vector<features::LyingShape>& shapes, const ShapeSet& extra = {}) {
  const std::size_t sets = category_sets().size(), folds = static_cast<std::size_t>(d.cv.folds);
  std::vector<Eigen::MatrixXd> counts(sets * folds);
  std::vector<int> said_7(d.articles.size(), -1);  // each article is tested in one cell of the 7-category set
  core::parallel_for(ctx.pool, sets * folds, [&](std::size_t cell) {
    const std::vector<std::string>& cats = category_sets()[cell / folds].categories;
    const int fold = static_cast<int>(cell % folds);
    auto label = [&](const classification::LyingArticle& a) {
      return static_cast<int>(std::find(cats.begin(), cats.end(), a.category) - cats.begin());
    };
    std::vector<features::LyingShape> train;
    std::vector<std::string> train_categories;
    for (std::size_t a = 0; a < d.articles.size(); ++a)
      if (label(d.articles[a]) < static_cast<int>(cats.size()) && d.folds[a] != fold)
        for (int i : d.articles[a].items) {
          train.push_back(shapes[static_cast<std::size_t>(i)]);
          train_categories.push_back(d.articles[a].category);
        }
    for (std::size_t k = 0; k < extra.shapes.size(); ++k)
      if (std::find(cats.begin(), cats.end(), extra.categories[k]) != cats.end()) {
        train.push_back(extra.shapes[k]);
        train_categories.push_back(extra.categories[k]);
      }
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(cats.size()), static_cast<Eigen::Index>(cats.size()));
    classification::LyingShapeOptions o;
    o.seed = core::derive_seed(ctx.seed, 92);
    const auto model = classification::LyingShapeClassifier::train(train, train_categories, o);
    for (std::size_t a = 0; a < d.articles.size(); ++a) {
      const int t = label(d.articles[a]);
      if (t >= static_cast<int>(cats.size()) || d.folds[a] != fold) continue;
      std::vector<const features::LyingShape*> instances;
      for (int i : d.articles[a].items) instances.push_back(&shapes[static_cast<std::size_t>(i)]);
      const std::string& said = model.classify(instances);
      const auto s = std::find(cats.begin(), cats.end(), said) - cats.begin();
      c(t, s) += 1;
      if (category_sets()[cell / folds].key == "7") said_7[a] = static_cast<int>(s);
    }
    counts[cell] = c;
  });
  ShapeTables t;
  t.said_7 = std::move(said_7);
  for (std::size_t set = 0; set < sets; ++set) {
    Eigen::MatrixXd c = counts[set * folds];
    for (std::size_t f = 1; f < folds; ++f) c += counts[set * folds + f];
    const CategorySet& s = category_sets()[set];
    t.summary[s.key] = classification::mean_tpr(c);
    const Interval iv = bootstrap_rate_interval(clusters_from_confusion(c), core::derive_seed(ctx.seed, 91));
    t.intervals[s.key] = {iv.low, iv.high};
    t.confusion[s.key] = {{"categories", s.categories},
                          {"matrix", matrix_json(classification::row_normalised(c))},
                          {"counts", matrix_json(c)}};
  }
  return t;
}

/// Beyond [Diss]: the characteristic detectors (classification::LyingCharacteristicDetectors) on the 7-category
/// folds, fold f's trained on the instances of the articles outside f and of `extra`; and L-C-H / L-C-S-H on their
/// outputs: H = the means of the training articles' true characteristics [Diss §3.6.3], S searched on the
/// detectors' outputs on those training articles [Diss Algorithm 1]. Only the characteristic counts and the
/// L-C-H / L-C-S-H confusions of the result are filled; said_lcsh = each article's L-C-S-H category index.
struct DetectorResult {
  LyingCvResult r;
  std::vector<int> said_lcsh;

  void add(const DetectorResult& o) {
    r.confusion_lch += o.r.confusion_lch;
    r.confusion_lcsh += o.r.confusion_lcsh;
    for (std::size_t k = 0; k < static_cast<std::size_t>(core::kCharacteristicCount); ++k) {
      r.characteristic_correct[k] += o.r.characteristic_correct[k];
      r.characteristic_positives[k] += o.r.characteristic_positives[k];
      r.characteristic_true_positives[k] += o.r.characteristic_true_positives[k];
    }
    r.tested_articles += o.r.tested_articles;
    for (std::size_t a = 0; a < said_lcsh.size(); ++a)
      if (o.said_lcsh[a] >= 0) said_lcsh[a] = o.said_lcsh[a];
  }
};

Eigen::VectorXd characteristic_bits(const core::Characteristics& c) {
  return classification::characteristic_matrix({c}).row(0).transpose();
}

/// Articles as rows: the detectors' outputs, the true characteristics and the category index.
struct ArticleRows {
  std::vector<core::Characteristics> outputs, truth;
  std::vector<int> labels;
  void add(const classification::LyingCharacteristicDetectors& detectors,
           const std::vector<const features::LyingShape*>& instances, const core::Characteristics& t, int label) {
    outputs.push_back(detectors.detect(instances));
    truth.push_back(t);
    labels.push_back(label);
  }
};

/// The extra set's instances grouped by article.
std::vector<std::vector<const features::LyingShape*>> extra_articles(const ShapeSet& extra) {
  std::vector<std::vector<const features::LyingShape*>> out(static_cast<std::size_t>(extra.articles));
  for (std::size_t k = 0; k < extra.shapes.size(); ++k)
    out[static_cast<std::size_t>(extra.article[k])].push_back(&extra.shapes[k]);
  return out;
}

/// One fold of detector_cross_validation.
DetectorResult detector_fold(const ExperimentContext& ctx, const LyingData& d,
                             const std::vector<features::LyingShape>& shapes, const ShapeSet& extra, int f) {
  const std::vector<std::string>& cats = category_sets().back().categories;
  const int K = static_cast<int>(cats.size());
  auto label = [&](const std::string& c) { return static_cast<int>(std::find(cats.begin(), cats.end(), c) - cats.begin()); };
  auto instances_of = [&](const classification::LyingArticle& a) {
    std::vector<const features::LyingShape*> v;
    for (int i : a.items) v.push_back(&shapes[static_cast<std::size_t>(i)]);
    return v;
  };
  std::vector<features::LyingShape> train;
  std::vector<core::Characteristics> train_chars;
  for (std::size_t a = 0; a < d.articles.size(); ++a)
    if (d.folds[a] != f)
      for (int i : d.articles[a].items) {
        train.push_back(shapes[static_cast<std::size_t>(i)]);
        train_chars.push_back(d.articles[a].characteristics);
      }
  train.insert(train.end(), extra.shapes.begin(), extra.shapes.end());
  train_chars.insert(train_chars.end(), extra.characteristics.begin(), extra.characteristics.end());
  classification::LyingShapeOptions o = classification::LyingCharacteristicDetectors::default_options();
  o.seed = core::derive_seed(ctx.seed, 93);
  const auto detectors = classification::LyingCharacteristicDetectors::train(train, train_chars, o);
  // H and S from the training articles: the fold's others and the extra set's.
  ArticleRows rows;
  for (std::size_t a = 0; a < d.articles.size(); ++a)
    if (d.folds[a] != f) rows.add(detectors, instances_of(d.articles[a]), d.articles[a].characteristics, label(d.articles[a].category));
  const auto extras = extra_articles(extra);
  for (std::size_t e = 0, first = 0; e < extras.size(); first += extras[e].size(), ++e)
    rows.add(detectors, extras[e], extra.characteristics[first], label(extra.categories[first]));
  const auto means = classification::CategoryMeans::fit(classification::characteristic_matrix(rows.truth), rows.labels, K);
  const Eigen::MatrixXd masks =
      classification::search_selection_masks(means, classification::characteristic_matrix(rows.outputs), rows.labels)
          .masks;
  DetectorResult out;
  out.r.confusion_lch = out.r.confusion_lcsh = Eigen::MatrixXd::Zero(K, K);
  out.said_lcsh.assign(d.articles.size(), -1);
  for (std::size_t a = 0; a < d.articles.size(); ++a) {
    if (d.folds[a] != f) continue;
    const core::Characteristics said = detectors.detect(instances_of(d.articles[a]));
    out.r.count_characteristics(d.articles[a].characteristics, said);
    ++out.r.tested_articles;
    const int t = label(d.articles[a].category);
    out.r.confusion_lch(t, means.nearest(characteristic_bits(said))) += 1;
    out.said_lcsh[a] = means.nearest(characteristic_bits(said), masks);
    out.r.confusion_lcsh(t, out.said_lcsh[a]) += 1;
  }
  return out;
}

DetectorResult detector_cross_validation(const ExperimentContext& ctx, const LyingData& d,
                                         const std::vector<features::LyingShape>& shapes, const ShapeSet& extra) {
  const auto folds = static_cast<std::size_t>(d.cv.folds);
  std::vector<DetectorResult> per_fold(folds);
  core::report(ctx.progress, "lying characteristic detectors", 0, folds);
  core::parallel_for(
      ctx.pool, folds, [&](std::size_t f) { per_fold[f] = detector_fold(ctx, d, shapes, extra, static_cast<int>(f)); },
      [&](std::size_t done) { core::report(ctx.progress, "lying characteristic detectors", done, folds); });
  DetectorResult all = std::move(per_fold[0]);
  for (std::size_t f = 1; f < folds; ++f) all.add(per_fold[f]);
  all.r.categories = category_sets().back().categories;
  return all;
}

void write_shape(Report& report, const ShapeTables& shape, const ShapeTables* trained, const json& training_set,
                 const CvTables& t) {
  std::vector<std::vector<std::string>> rows;
  auto cell = [](const ShapeTables& st, const std::string& key) {
    const json& iv = st.intervals.at(key);
    return percent_with_interval(st.summary.at(key).get<double>(), {iv[0].get<double>(), iv[1].get<double>()});
  };
  for (const CategorySet& s : category_sets()) {
    std::vector<std::string> row = {s.key, cell(shape, s.key)};
    if (trained) row.push_back(cell(*trained, s.key));
    for (const std::string m : {"baseline*", "L-C-S-H*"}) {
      const json& ivm = t.intervals.at(m).at(s.key).at("local+global");
      row.push_back(percent_with_interval(t.improved.at(m).at(s.key).at("local+global").get<double>(),
                                          {ivm[0].get<double>(), ivm[1].get<double>()}));
    }
    rows.push_back(row);
  }
  report.add_markdown(
      "## Beyond [Diss]: the outline classifier, mean TPR [95% interval]\n\nSame folds. Each instance's mask is turned "
      "so its major axis is vertical and mirrored by its third moments; its HOG, width and height profiles, Fourier "
      "magnitudes, the grey image's HOG inside it, its size in metres and its share on the image border go into one "
      "RBF SVM per category against the rest (class-balanced C, Platt probabilities); an article is the category of "
      "the highest summed log-probability over its instances (`classification/lying_shape_classifier.hpp`)." +
      (trained ? " \"+ training set\": each fold's classifier also learns from " +
                     std::to_string(training_set.at("articles").get<int>()) + " other articles × " +
                     std::to_string(training_set.at("instances").get<int>()) +
                     " instances, the seven categories in equal numbers, generated from seed " +
                     std::to_string(training_set.at("seed").get<std::uint64_t>()) +
                     " (no article of the protocol's dataset; `--train-articles`)."
               : std::string()) +
      " Beside it, our settings of [Diss]'s baseline and L-C-S-H on local+global features.\n\n" +
      markdown_table(trained ? std::vector<std::string>{"# categories", "outline SVM (ours)", "outline SVM + training set",
                                                        "baseline* l+g", "L-C-S-H* l+g"}
                             : std::vector<std::string>{"# categories", "outline SVM (ours)", "baseline* l+g", "L-C-S-H* l+g"},
                     rows));
  const ShapeTables& best = trained ? *trained : shape;
  const json& c = best.confusion.at("7");
  const std::string name = trained ? "outline SVM + training set" : "outline SVM";
  report.add_figure("lying_confusion_outline_svm_7.png",
                    draw_confusion_matrix(c.at("categories").get<std::vector<std::string>>(),
                                          c.at("matrix").get<std::vector<std::vector<double>>>(),
                                          name + ", 7 categories: mean TPR " + percent(best.summary.at("7").get<double>())),
                    "The " + name + ", 7 categories: confusion matrix (rows = true category)");
}

/// Beyond [Diss]: L-C-H and L-C-S-H on the outline detectors against their own baseline, the outline SVM on the
/// same instances and training set (7 categories), with the paired 95 % interval of the difference.
void write_detector_lcsh(Report& report, const ExperimentContext& ctx, const LyingData& d, const DetectorResult& det,
                         const ShapeTables& baseline, bool trained) {
  const std::vector<std::string>& cats = category_sets().back().categories;
  std::vector<RateCluster> lcsh, base;
  for (std::size_t a = 0; a < d.articles.size(); ++a) {
    const int t = static_cast<int>(std::find(cats.begin(), cats.end(), d.articles[a].category) - cats.begin());
    if (det.said_lcsh[a] < 0 || baseline.said_7[a] < 0) continue;
    lcsh.push_back({t, det.said_lcsh[a] == t ? 1 : 0, 1});
    base.push_back({t, baseline.said_7[a] == t ? 1 : 0, 1});
  }
  const double r_lch = classification::mean_tpr(det.r.confusion_lch), r_lcsh = mean_category_rate(lcsh),
               r_base = mean_category_rate(base);
  const Interval iv_lch = bootstrap_rate_interval(clusters_from_confusion(det.r.confusion_lch), core::derive_seed(ctx.seed, 91));
  const Interval iv_lcsh = bootstrap_rate_interval(lcsh, core::derive_seed(ctx.seed, 91));
  const Interval iv_base = bootstrap_rate_interval(base, core::derive_seed(ctx.seed, 91));
  const Interval diff = bootstrap_difference_interval(lcsh, base, core::derive_seed(ctx.seed, 94));
  const bool beats = diff.low > 0;
  const std::string baseline_name = trained ? "outline SVM + training set" : "outline SVM";
  report.results["outline_lcsh"] = {
      {"categories", cats},
      {"lch_mean_tpr", r_lch},
      {"lch_interval_95", {iv_lch.low, iv_lch.high}},
      {"lcsh_mean_tpr", r_lcsh},
      {"lcsh_interval_95", {iv_lcsh.low, iv_lcsh.high}},
      {"baseline", baseline_name},
      {"baseline_mean_tpr", r_base},
      {"difference_interval_95", {diff.low, diff.high}},
      {"lcsh_beats_baseline", beats},
      {"confusion_lcsh", matrix_json(det.r.confusion_lcsh)}};
  auto signed_points = [](double v) { return (v >= 0 ? "+" : "") + fixed(100 * v, 1); };
  report.add_markdown(
      "## Beyond [Diss]: L-C-S-H on the outline detectors (7 categories)\n\n[Diss]'s upper levels on our mid-level: "
      "each article's 27 detected characteristics (the outline detectors above) classified by the nearest category "
      "mean of the training articles' true characteristics (L-C-H), and with selection masks searched on the "
      "detectors' outputs on those training articles (L-C-S-H, [Diss Algorithm 1]). Its own baseline is the " +
      baseline_name +
      ": a category SVM on the same instances and training articles. Difference: paired stratified bootstrap over "
      "the test articles (each article scored by both).\n\n" +
      markdown_table({"method", "mean TPR [95% interval]"},
                     {{"L-C-H (outline detectors)", percent_with_interval(r_lch, iv_lch)},
                      {"L-C-S-H (outline detectors)", percent_with_interval(r_lcsh, iv_lcsh)},
                      {baseline_name + " (its baseline)", percent_with_interval(r_base, iv_base)},
                      {"L-C-S-H minus baseline [points]",
                       signed_points(r_lcsh - r_base) + " [" + signed_points(diff.low) + ", " + signed_points(diff.high) + "]"}}) +
      "\n" +
      (beats ? std::string("L-C-S-H on the outline detectors beats its baseline: the interval excludes zero.")
             : std::string("L-C-S-H on the outline detectors does not beat its baseline: the interval of the "
                           "difference does not exclude zero or lies below it.")) +
      "\n");
}

/// Per characteristic (7 categories): test accuracy and TPR by feature set.
struct CharacteristicTables {
  json acc_by, tpr;  ///< {feature set: {characteristic: value}}
};

CharacteristicTables characteristic_tables(const std::map<std::string, LyingCvResult>& seven) {
  const auto& names = core::characteristic_names();
  json char_acc_by, char_tpr;
  for (const auto& [fname, r] : seven) {
    json acc, tpr;
    for (std::size_t k = 0; k < static_cast<std::size_t>(core::kCharacteristicCount); ++k)
      tpr[names[k]] = r.characteristic_positives[k] > 0
                          ? static_cast<double>(r.characteristic_true_positives[k]) / r.characteristic_positives[k]
                          : std::nan("");
    char_tpr[fname] = tpr;
    for (int k = 0; k < core::kCharacteristicCount; ++k)
      acc[names[static_cast<std::size_t>(k)]] =
          r.tested_articles > 0
              ? static_cast<double>(r.characteristic_correct[static_cast<std::size_t>(k)]) / r.tested_articles
              : std::nan("");
    char_acc_by[fname] = acc;
  }
  return {char_acc_by, char_tpr};
}

// Fig. 3.25: training TPR of each category against characteristics removed, mean over folds.
LineChart selection_chart(const LyingCvResult& r, const std::string& title, json& curves) {
  LineChart chart;
  chart.title = title;
  chart.x_label = "characteristics removed";
  chart.y_label = "training TPR";
  chart.y_min = 0;
  chart.y_max = 1;
  for (std::size_t w = 0; w < r.categories.size(); ++w) {
    std::vector<double> mean(core::kCharacteristicCount + 1, 0.0);
    int n = 0;
    double removed = 0;
    for (const auto& fold_curves : r.curves) {
      if (w >= fold_curves.size() || fold_curves[w].score.empty()) continue;
      for (std::size_t k = 0; k < mean.size(); ++k) mean[k] += fold_curves[w].score[k];
      removed += fold_curves[w].removed;
      ++n;
    }
    if (n == 0) continue;
    LineSeries s;
    s.name = r.categories[w];
    for (std::size_t k = 0; k < mean.size(); ++k) {
      mean[k] /= n;
      s.x.push_back(static_cast<double>(k));
      s.y.push_back(mean[k]);
    }
    curves[s.name] = {{"tpr", mean}, {"mean_removed", removed / n}, {"folds", n}};
    chart.series.push_back(std::move(s));
  }
  return chart;
}

void write_results(Report& report, const LyingData& d, const CvTables& t, const CharacteristicTables& ch,
                   const json& curves, const json& curves_cv) {
  const auto& summary = t.summary;
  const auto& confusion = t.confusion;
  const auto& improved = t.improved;
  const auto& intervals = t.intervals;
  const auto& improved_confusion = t.improved_confusion;
  const json& char_acc_by = ch.acc_by;
  const json& char_tpr = ch.tpr;
  const json char_acc = ch.acc_by.at("local+global");
  const auto& articles = d.articles;
  const auto& instances = d.instances;
  const auto& per_category = d.per_category;
  report.results["summary"] = summary;
  report.results["confusion"] = confusion;
  report.results["characteristic_accuracy"] = char_acc;
  report.results["diss_summary"] = diss_table_6_1();
  // `classify lying` with --preset diss ([Diss]'s SVM settings) and without (ours, the "*" rows).
  report.results["presets"] = {{"diss", "L-C-S-H"}, {"default", "L-C-S-H*"}};
  report.results["diss_lch"] = diss_lch();
  report.results["improved_summary"] = improved;
  report.results["mean_tpr_interval_95"] = intervals;  // [low, high] per method, category set, features
  report.results["improved_confusion"] = improved_confusion;
  report.results["characteristic_accuracy_by_features"] = char_acc_by;
  report.results["characteristic_tpr_by_features"] = char_tpr;
  report.results["selection_curves"] = {{"category_set", "3"},
                                        {"features", "local+global"},
                                        {"curves", curves},
                                        {"curves_cross_validated_input", curves_cv}};
  report.results["dataset"] = {{"articles", articles.size()}, {"instances", instances}, {"per_category", per_category}};

  report.config["folds"] = d.cv.folds;
  report.config["cv_seed"] = d.cv.seed;
  report.config["category_sets"] = json::object();
  for (const CategorySet& s : category_sets()) report.config["category_sets"][s.key] = s.categories;
  report.config["codebook_max_training_descriptors"] = d.article_options.sift_codebook.max_training_descriptors;
  report.config["codebook_max_iterations"] = d.article_options.sift_codebook.max_iterations;
  report.config["diss_method"] = {
      {"svm", "libsvm RBF C-SVC, C = 1, gamma = 1/num_features (libsvm defaults; [Diss] names none)"},
      {"characteristic_output", "binary, f(x) > 0 [Diss 3.6.1]"},
      {"baseline", "one-vs-all, highest Platt probability [Diss 3.6.2]"},
      {"means", "ground-truth characteristics of the training articles [Diss 3.6.3]"},
      {"selection",
       "backward elimination, per-category training TPR on the C level's training outputs, mask at the last "
       "peak [Diss 3.3.5.2, 3.6.4]; categories searched in order with earlier masks applied"}};
  report.config["improved_method"] = {
      {"*", "as [Diss] but gamma = 1/(num_features * variance) and class-balanced C (C+/C- = n-/n+)"},
      {"**",
       "as * and the selection masks searched on inner 5-fold cross-validated characteristic outputs of the "
       "training articles"}};
}

void write_dataset_paragraph(Report& report, const LyingData& d, bool quick) {
  const auto& articles = d.articles;
  const auto& instances = d.instances;
  auto per_category = d.per_category;
  const auto& cv = d.cv;
  std::ostringstream md;
  md << "# Lying classification: L-C-S-H against the SVM baseline ([Diss] §3.6, Table 6.1)\n\n"
     << articles.size() << " simulated articles (" << instances << " instances; ";
  bool first = true;
  for (const std::string& c : core::lying_categories()) {
    md << (first ? "" : ", ") << per_category[c] << " " << c;
    first = false;
  }
  md << "), " << cv.folds << "-fold cross-validation with all instances of an article in one fold"
     << (quick ? " (quick run: 3 articles per category, 2 instances each, small codebook fits)" : "") << ".";
  report.add_markdown(md.str());
}

const json* diss_cell(const std::string& m, const std::string& set, const std::string& f) {
  static const json diss = diss_table_6_1(), dlch = diss_lch();
  if (m != "L-C-H" && diss.contains(m)) return &diss[m][set][f];
  if (m == "L-C-H" && dlch.contains(set)) return &dlch[set][f];
  return nullptr;
}

void write_table_6_1(Report& report, const json& summary) {
  auto cell_text = [](double ours, const json* theirs) {
    return percent(ours) + (theirs ? " (" + percent(theirs->get<double>()) + ")" : " (n/a)");
  };
  std::vector<std::vector<std::string>> rows;
  for (const std::string& m : methods())
    for (const CategorySet& s : category_sets()) {
      std::vector<std::string> row = {m, s.key};
      for (FeatureSet fs : feature_sets()) {
        const std::string f = features::feature_set_name(fs);
        row.push_back(cell_text(summary.at(m).at(s.key).at(f).get<double>(), diss_cell(m, s.key, f)));
      }
      rows.push_back(row);
    }
  report.add_markdown(
      "## Table 6.1: mean TPR, ours ([Diss])\n\n[Diss] values for L-C-H are from its Tables 3.6 and 3.7 "
      "(4 categories not reported there).\n\n" +
      markdown_table({"method", "# categories", "local", "global", "local+global"}, rows));
}

/// Returns the cells in which L-C-S-H beats the baseline, and all cells.
std::pair<int, int> write_increase(Report& report, const json& summary) {
  const json diss = diss_table_6_1();
  std::vector<std::vector<std::string>> rows;
  int lcsh_wins = 0, total_cells = 0;
  for (const CategorySet& s : category_sets()) {
    std::vector<std::string> row = {s.key};
    for (FeatureSet fs : feature_sets()) {
      const std::string f = features::feature_set_name(fs);
      const double ours =
          summary.at("L-C-S-H").at(s.key).at(f).get<double>() - summary.at("baseline").at(s.key).at(f).get<double>();
      const double theirs = diss["L-C-S-H"][s.key][f].get<double>() - diss["baseline"][s.key][f].get<double>();
      lcsh_wins += ours > 0;
      ++total_cells;
      row.push_back(fixed(100 * ours, 2) + " (" + fixed(100 * theirs, 2) + ")");
    }
    rows.push_back(row);
  }
  report.add_markdown("## Increase from baseline to L-C-S-H, TPR points, ours ([Diss])\n\n" +
                      markdown_table({"# categories", "local", "global", "local+global"}, rows));

  return {lcsh_wins, total_cells};
}

void write_improved(Report& report, const CvTables& t) {
  const json& summary = t.summary;
  const json& improved = t.improved;
  std::vector<std::vector<std::string>> rows;
  for (const Variant& v : variants()) {
    if (v.suffix.empty()) continue;
    for (const std::string& m : v.methods)
      for (const CategorySet& s : category_sets()) {
        std::vector<std::string> row = {m + v.suffix, s.key};
        for (FeatureSet fs : feature_sets()) {
          const std::string f = features::feature_set_name(fs);
          row.push_back(percent(improved.at(m + v.suffix).at(s.key).at(f).get<double>()) + " (" +
                        percent(summary.at(m).at(s.key).at(f).get<double>()) + ")");
        }
        rows.push_back(row);
      }
  }
  report.add_markdown(
      "## Beyond [Diss]: our settings, mean TPR, ours ([Diss]'s settings)\n\nSame folds, codebooks "
      "and means. (*) the SVMs use gamma = 1/(d var) and class-balanced C; (**) as (*), and the "
      "selection masks are searched on inner cross-validated characteristic outputs of the training "
      "articles (RBF SVMs reproduce their own training labels, so on the training outputs every mask "
      "looks harmless).\n\n" +
      markdown_table({"method", "# categories", "local", "global", "local+global"}, rows));
}

void write_intervals(Report& report, const CvTables& t) {
  const json& summary = t.summary;
  const json& improved = t.improved;
  std::vector<std::vector<std::string>> rows;
  for (const auto& [key, by_set] : t.intervals.items()) {
    if (!by_set.contains("7")) continue;
    std::vector<std::string> row = {key};
    for (FeatureSet fs : feature_sets()) {
      const std::string f = features::feature_set_name(fs);
      const json& iv = by_set.at("7").at(f);
      const double rate = (summary.contains(key) ? summary : improved).at(key).at("7").at(f).get<double>();
      row.push_back(percent_with_interval(rate, {iv[0].get<double>(), iv[1].get<double>()}));
    }
    rows.push_back(row);
  }
  report.add_markdown(
      "## Beyond [Diss]: how sure these rates are (7 categories)\n\nMean TPR with its 95% interval: "
      "stratified bootstrap over the test articles (2000 resamples; each article is tested once, in "
      "its fold), percentile interval. [Diss] reports point estimates only; differences smaller than "
      "these intervals are not evidence either way.\n\n" +
      markdown_table({"method", "local", "global", "local+global"}, rows));
}

/// TPR, TNR and their mean (balanced accuracy) of characteristic k over the test articles; NaN where a
/// class had no test article.
struct CharacteristicRates {
  double tpr, tnr, balanced;
};
CharacteristicRates characteristic_rates(const LyingCvResult& r, std::size_t k) {
  const int positives = r.characteristic_positives[k], negatives = r.tested_articles - positives;
  const int tp = r.characteristic_true_positives[k], tn = r.characteristic_correct[k] - tp;
  const double nan = std::nan("");
  const double tpr = positives > 0 ? static_cast<double>(tp) / positives : nan;
  const double tnr = negatives > 0 ? static_cast<double>(tn) / negatives : nan;
  return {tpr, tnr, (tpr + tnr) / 2};
}

/// results.characteristic_rates: {"[Diss]" | "*" | "outline detectors": {characteristic: {tpr, tnr,
/// balanced_accuracy}}} on local+global features (the detectors: on the outline and colour), 7 categories, and the
/// mean balanced accuracy of each.
json characteristic_rates_json(const CvTables& t, const LyingCvResult* detectors) {
  const auto& names = core::characteristic_names();
  json out, mean;
  std::vector<std::pair<std::string, const LyingCvResult*>> sources = {{"[Diss]", &t.seven.at("local+global")},
                                                                       {"*", &t.seven_lg_improved}};
  if (detectors) sources.emplace_back("outline detectors", detectors);
  for (const auto& [key, r] : sources) {
    double sum = 0;
    int n = 0;
    for (std::size_t k = 0; k < names.size(); ++k) {
      const CharacteristicRates c = characteristic_rates(*r, k);
      out[key][names[k]] = {{"tpr", c.tpr}, {"tnr", c.tnr}, {"balanced_accuracy", c.balanced}};
      if (std::isfinite(c.balanced)) {
        sum += c.balanced;
        ++n;
      }
    }
    mean[key] = n > 0 ? sum / n : std::nan("");
  }
  return {{"rates", out}, {"mean_balanced_accuracy", mean}};
}

void write_characteristics(Report& report, const LyingData& d, const CharacteristicTables& ch, const CvTables& t,
                           const LyingCvResult* detectors) {
  const auto& names = core::characteristic_names();
  const auto& articles = d.articles;
  const json& char_acc = ch.acc_by.at("local+global");
  const json& char_acc_by = ch.acc_by;
  const json& char_tpr = ch.tpr;
  const json rates = characteristic_rates_json(t, detectors);
  auto pct = [](const json& v) { return v.is_number() && std::isfinite(v.get<double>()) ? percent(v.get<double>()) : "n/a"; };
  std::vector<std::vector<std::string>> rows;
  double acc_sum = 0, acc_min = 1, acc_max = 0;
  for (int k = 0; k < core::kCharacteristicCount; ++k) {
    const std::string& n = names[static_cast<std::size_t>(k)];
    int carriers = 0;
    for (const auto& a : articles) carriers += a.characteristics.test(static_cast<std::size_t>(k));
    const double a = char_acc.at(n).get<double>();
    acc_sum += a;
    acc_min = std::min(acc_min, a);
    acc_max = std::max(acc_max, a);
    const json& diss = rates.at("rates").at("[Diss]").at(n);
    const json& ours = rates.at("rates").at("*").at(n);
    rows.push_back({n, std::to_string(carriers), percent(a), pct(char_tpr.at("local+global").at(n)), pct(diss.at("tnr")),
                    percent(char_acc_by.at("local").at(n).get<double>()),
                    percent(char_acc_by.at("global").at(n).get<double>()), pct(ours.at("tpr")), pct(ours.at("tnr")),
                    pct(ours.at("balanced_accuracy"))});
    if (detectors) {
      const json& o = rates.at("rates").at("outline detectors").at(n);
      rows.back().insert(rows.back().end(), {pct(o.at("tpr")), pct(o.at("tnr")), pct(o.at("balanced_accuracy"))});
    }
  }
  std::vector<std::string> header = {"characteristic", "articles with it", "accuracy l+g", "TPR l+g", "TNR l+g",
                                     "accuracy local", "accuracy global", "TPR* l+g", "TNR* l+g",
                                     "balanced accuracy* l+g"};
  if (detectors) header.insert(header.end(), {"TPR outline", "TNR outline", "balanced accuracy outline"});
  report.add_markdown(
      "## Characteristic SVMs: test accuracy (7 categories)\n\n[Diss §3.6.3]: 16% to 96%, mean 63% "
      "(local and global features). Ours with [Diss]'s settings, local+global: " +
      percent(acc_min) + " to " + percent(acc_max) + ", mean " + percent(acc_sum / core::kCharacteristicCount) +
      ". A characteristic few articles carry is scored high by an SVM that always says \"absent\"; the "
      "TPR and TNR columns (the share of the articles with it that were found, of those without it that were not) "
      "show that, and their mean, the balanced accuracy, does not reward it. Mean balanced accuracy: " +
      pct(rates.at("mean_balanced_accuracy").at("[Diss]")) + " with [Diss]'s settings, " +
      pct(rates.at("mean_balanced_accuracy").at("*")) + " with ours (*, class-balanced C, unit-free gamma)" +
      (detectors ? ", " + pct(rates.at("mean_balanced_accuracy").at("outline detectors")) +
                       " with the outline detectors (ours: one class-balanced RBF SVM per characteristic on each "
                       "instance's outline, inner edges, size and colour histogram, trained with the training set; an "
                       "article has a characteristic when its instances' mean decision value is > 0)"
                 : std::string()) +
      ".\n\n" + markdown_table(header, rows));
  report.results["characteristic_rates"] = rates;
}

void write_failures(Report& report, const CvTables& t, std::pair<int, int> wins) {
  const int lcsh_wins = wins.first, total_cells = wins.second;
  const LyingCvResult& seven_lg = t.seven.at("local+global");
  std::ostringstream honest;
  honest << "## Where the method fails\n\n"
         << "L-C-S-H beats the baseline in " << lcsh_wins << " of " << total_cells << " cells here ([Diss]: 9 of 9). ";
  for (const CategorySet& s : category_sets()) {
    if (s.key != "7") continue;
    const Eigen::MatrixXd c = classification::row_normalised(seven_lg.confusion_lcsh);
    std::vector<std::string> zero;
    for (int w = 0; w < c.rows(); ++w)
      if (c(w, w) == 0.0 && seven_lg.confusion_lcsh.row(w).sum() > 0)
        zero.push_back(s.categories[static_cast<std::size_t>(w)]);
    honest << "With 7 categories and local+global features, L-C-S-H never recognises: "
           << (zero.empty() ? std::string("none") : "");
    for (std::size_t i = 0; i < zero.size(); ++i) honest << (i ? ", " : "") << zero[i];
    honest << ". ";
  }
  honest << "With libsvm's default gamma = 1/534 on features scaled to 0..100, the RBF kernel between two different "
            "articles is close to 0, so the SVMs memorise their training set and answer mostly one class on new "
            "articles; the starred rows show what a unit-free gamma and balanced classes change.";
  report.add_markdown(honest.str());
}

void write_figures(Report& report, const CvTables& t, const LineChart& chart, const LineChart& chart_cv) {
  const json& confusion = t.confusion;
  const json& summary = t.summary;
  for (const std::string& m : methods())
    for (const CategorySet& s : category_sets()) {
      std::vector<cv::Mat> images;
      std::vector<std::string> captions;
      for (FeatureSet fs : feature_sets()) {
        const std::string f = features::feature_set_name(fs);
        const json& c = confusion.at(m).at(s.key).at(f);
        std::vector<std::vector<double>> mat = c.at("matrix").get<std::vector<std::vector<double>>>();
        images.push_back(draw_confusion_matrix(s.categories, mat,
                                               m + ", " + s.key + " categories, " + f + ": mean TPR " +
                                                   percent(summary.at(m).at(s.key).at(f).get<double>())));
        captions.push_back(f);
      }
      std::string file = "lying_confusion_" + m + "_" + s.key + ".png";
      for (char& ch : file)
        if (ch == '-') ch = '_';
      report.add_figure(file, image_strip(images, captions, 360),
                        m + ", " + s.key +
                            " categories: confusion matrices (rows = true category), local / global / "
                            "local+global features");
    }
  if (!chart.series.empty())
    report.add_figure("lying_selection_curves.png", draw_line_chart(chart),
                      "Training TPR of each category as characteristics are removed from its mean (mean over folds), "
                      "cf. [Diss] Fig. 3.25; the search classifies the C level's outputs on its own training articles");
  if (!chart_cv.series.empty())
    report.add_figure("lying_selection_curves_cross_validated.png", draw_line_chart(chart_cv),
                      "The same search on inner cross-validated C outputs (**), with our SVM settings");
}

}  // namespace

void run_lying_experiment(const ExperimentContext& ctx, const LyingExperimentOptions& options) {
  if (auto e = options.validate()) throw Error("experiment lying", *e);
  if (ctx.sharded()) {  // a shard makes its share of the dataset only; the unsharded run writes the report
    json config;
    lying_dataset(ctx, options, config);
    lying_training_set(ctx, options, config);
    return;
  }
  Report report("lying", run_info(ctx, options.to_json(), options.flags()));
  StageClock clock{report};
  // Set-up and run: the data, the cross-validation of every cell.
  const LyingData data = prepare_data(ctx, options, report, clock);
  const CvTables t = cross_validate_all(ctx, data);
  clock.done("cross_validation");
  const std::vector<features::LyingShape> shapes = instance_shapes(ctx, data.index, data.articles);
  const ShapeTables shape = shape_cross_validation(ctx, data, shapes);
  const ShapeSet training_set = training_set_shapes(ctx, lying_training_set(ctx, options, report.config));
  clock.done("outline_classifier");
  std::optional<ShapeTables> trained;
  if (!training_set.empty()) trained = shape_cross_validation(ctx, data, shapes, training_set);
  clock.done("outline_classifier_with_training_set");
  const DetectorResult detectors = detector_cross_validation(ctx, data, shapes, training_set);
  clock.done("characteristic_detectors");

  // Score: the characteristics, the selection curves.
  const CharacteristicTables ch = characteristic_tables(t.seven);
  json curves, curves_cv;
  const LineChart chart = selection_chart(t.three_lg, "Fig. 3.25: training C outputs, 3 categories, l+g", curves);
  const LineChart chart_cv =
      selection_chart(t.three_lg_cv, "Fig. 3.25 (**): cross-validated C outputs, 3 cat., l+g", curves_cv);

  // Write.
  write_results(report, data, t, ch, curves, curves_cv);
  report.results["outline_svm"] = shape.to_json();
  if (trained) report.results["outline_svm_trained"] = trained->to_json();
  write_dataset_paragraph(report, data, ctx.quick);
  write_table_6_1(report, t.summary);
  const std::pair<int, int> wins = write_increase(report, t.summary);
  write_improved(report, t);
  write_intervals(report, t);
  write_shape(report, shape, trained ? &*trained : nullptr, report.config.value("training_set", json::object()), t);
  write_characteristics(report, data, ch, t, &detectors.r);
  write_detector_lcsh(report, ctx, data, detectors, trained ? *trained : shape, trained.has_value());
  write_failures(report, t, wins);
  write_figures(report, t, chart, chart_cv);
  clock.done("report");
  report.write();
}

}  // namespace clothsense::experiments
