#include "clothsense/classification/hanging_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/json_number.hpp"
#include "hanging_shape_model.hpp"

namespace clothsense::classification {

using features::EdgePoints;
using features::SilhouetteFeatures;
using nlohmann::json;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kFormatName = "clothsense-hanging-model";
}  // namespace

HangingClassifierOptions HangingClassifierOptions::diss() {
  HangingClassifierOptions o;
  o.test = "combo_a";  // [Diss §3.5.1]
  return o;
}

bool is_hanging_shape_method(const std::string& test) { return test == kHangingShapeSvm; }

std::optional<std::string> HangingShapeOptions::validate() const {
  if (!(C > 0) || !std::isfinite(C)) return "C must be > 0";
  if (!(gamma_factor > 0) || !std::isfinite(gamma_factor)) return "gamma_factor must be > 0";
  for (double w : {hog_weight, profile_weight, scalar_weight, fourier_weight, gray_hog_weight, size_weight})
    if (!(w >= 0) || !std::isfinite(w)) return "group weights must be >= 0";
  if (!(hog_weight + profile_weight + scalar_weight + fourier_weight + gray_hog_weight + size_weight > 0))
    return "at least one group weight must be > 0";
  if (!(probability_floor > 0 && probability_floor < 1)) return "probability_floor must be in (0, 1)";
  if (!(binary_edges_temperature >= 0) || !std::isfinite(binary_edges_temperature))
    return "binary_edges_temperature must be >= 0";
  return std::nullopt;
}

std::optional<std::string> HangingClassifierOptions::validate() const {
  if (auto e = view.validate()) return "view: " + *e;
  if (is_hanging_shape_method(test)) {
    if (auto e = shape.validate()) return "shape: " + *e;
  } else {
    try {
      hanging_test(test);
    } catch (const Error& e) {
      return std::string(e.what()) + ", " + kHangingShapeSvm;
    }
  }
  if (!(percentile > 0.0 && percentile <= 1.0)) return "percentile must be in (0, 1]";
  return std::nullopt;
}

struct HangingClassifier::Query {
  const SilhouetteFeatures* view = nullptr;
  cv::Mat be_dist, ce_dist;  // distance maps of the query's edge sets over the image (empty if unused)
  cv::Rect be_box, ce_box;
};

void HangingClassifier::check_references() {
  if (auto e = options_.validate()) throw Error("hanging classifier options", *e);
  if (refs_.size() < 2) throw Error("hanging classifier", "need at least two reference views");
  if (refs_.features.size() != refs_.labels.size()) throw Error("hanging classifier", "labels and features differ in count");
  if (!is_hanging_shape_method(options_.test)) w_ = hanging_test(options_.test).weights;
  else if (options_.shape.binary_edges_temperature > 0) w_ = hanging_test("binary_edges").weights;
  else w_ = HangingFeatureVector{};
  image_size_ = refs_.features.front().image_size;
  by_category_.clear();
  by_article_.clear();
  for (std::size_t i = 0; i < refs_.size(); ++i) {
    if (refs_.features[i].image_size != image_size_)
      throw Error("hanging classifier", "reference " + refs_.labels[i].id + " has another image size than " +
                                            refs_.labels.front().id);
    by_category_[refs_.labels[i].category].push_back(static_cast<int>(i));
    by_article_[refs_.labels[i].article].push_back(static_cast<int>(i));
  }
}

HangingClassifier::HangingClassifier(HangingDataset references, const HangingClassifierOptions& options,
                                     const core::ProgressFn& progress)
    : refs_(std::move(references)), options_(options) {
  check_references();
  if (is_hanging_shape_method(options_.test)) {
    shape_ = std::make_shared<const detail::HangingShapeModel>(
        detail::HangingShapeModel::train(refs_.features, refs_.labels, options_.shape, progress));
    m_ = {1, 1, 1, 1};
    if (options_.shape.binary_edges_temperature <= 0) return;
  }
  // [Diss §3.3.1] "each value m_i is the 95th percentile of f_i among all the images in the dataset".
  m_ = hanging_normalisers(hanging_pair_distances(refs_.features, progress), {}, options_.percentile);
}

HangingClassifier::HangingClassifier(HangingDataset references, const HangingClassifierOptions& options,
                                     const HangingFeatureVector& normalisers)
    : refs_(std::move(references)), options_(options), m_(normalisers) {
  check_references();
  if (is_hanging_shape_method(options_.test))
    shape_ = std::make_shared<const detail::HangingShapeModel>(
        detail::HangingShapeModel::train(refs_.features, refs_.labels, options_.shape));
}

std::map<std::string, double> HangingClassifier::category_probabilities(const SilhouetteFeatures& view) const {
  if (!shape_) throw Error("hanging classifier", "test " + options_.test + " gives no probabilities (only " +
                                                     kHangingShapeSvm + " does)");
  if (view.image_size != image_size_)
    throw Error("hanging classifier", "view " + std::to_string(view.image_size.width) + "x" +
                                          std::to_string(view.image_size.height) + " does not match the model's " +
                                          std::to_string(image_size_.width) + "x" + std::to_string(image_size_.height));
  const std::vector<double> p = shape_->probabilities(view);
  std::map<std::string, double> out;
  for (std::size_t c = 0; c < p.size(); ++c) out[shape_->categories()[c]] = p[c];
  return out;
}

HangingClassifier::HangingClassifier(HangingDataset references, const HangingClassifierOptions& options,
                                     const HangingFeatureVector& normalisers,
                                     std::shared_ptr<const detail::HangingShapeModel> shape)
    : refs_(std::move(references)), options_(options), m_(normalisers), shape_(std::move(shape)) {
  check_references();
}

std::map<std::string, double> HangingClassifier::shape_scores(const SilhouetteFeatures& view) const {
  std::map<std::string, double> out;
  for (const auto& [category, prob] : category_probabilities(view))
    out[category] = -std::log(std::max(prob, options_.shape.probability_floor));
  if (options_.shape.binary_edges_temperature > 0) {
    const Query q = prepare(view);
    for (auto& [category, s] : out) {
      const auto it = by_category_.find(category);
      if (it != by_category_.end()) s += nearest(q, it->second).first / options_.shape.binary_edges_temperature;
    }
  }
  return out;
}

SilhouetteFeatures HangingClassifier::view_features(const cv::Mat& color, const cv::Mat& background) const {
  return hanging_view_features(color, background, options_.view);
}

SilhouetteFeatures HangingClassifier::view_features(const HangingViewImages& view) const {
  return hanging_view_features(view, options_.view);
}

HangingClassifier::Query HangingClassifier::prepare(const SilhouetteFeatures& view) const {
  if (view.image_size != image_size_)
    throw Error("hanging classifier", "view " + std::to_string(view.image_size.width) + "x" +
                                          std::to_string(view.image_size.height) + " does not match the model's " +
                                          std::to_string(image_size_.width) + "x" + std::to_string(image_size_.height));
  Query q;
  q.view = &view;
  const cv::Rect full(0, 0, image_size_.width, image_size_.height);
  if (w_[2] != 0 && !view.silhouette_edges.empty()) {
    q.be_dist = features::distance_map(view.silhouette_edges, full);
    q.be_box = features::bounding_box(view.silhouette_edges);
  }
  if (w_[3] != 0 && !view.gray_edges.empty()) {
    q.ce_dist = features::distance_map(view.gray_edges, full);
    q.ce_box = features::bounding_box(view.gray_edges);
  }
  return q;
}

namespace {

// Lower bound of H(Q, D): h(D, Q), exact for the empty cases.
double hausdorff_lower_bound(const EdgePoints& q, const cv::Mat& q_dist, const EdgePoints& d) {
  if (q.empty() || d.empty()) return q.empty() && d.empty() ? 0.0 : kInf;
  return features::directed_hausdorff(d, q_dist);
}

// H(Q, D) = max(h(D, Q), h(Q, D)) given h(D, Q): the second term from D's distance map over the
// bounding box of Q ∪ D.
double hausdorff_complete(const EdgePoints& q, const cv::Rect& q_box, const EdgePoints& d, double h_dq) {
  if (q.empty() || d.empty()) return h_dq;
  const cv::Rect window = q_box | features::bounding_box(d);
  return std::max(h_dq, features::directed_hausdorff(q, features::distance_map(d, window), window.tl()));
}

}  // namespace

std::pair<double, int> HangingClassifier::nearest(const Query& q, const std::vector<int>& candidates) const {
  const SilhouetteFeatures& v = *q.view;
  struct Cand {
    double lb;
    int index;
    HangingFeatureVector f;
  };
  std::vector<Cand> cands;
  cands.reserve(candidates.size());
  for (int j : candidates) {
    const SilhouetteFeatures& d = refs_.features[static_cast<std::size_t>(j)];
    HangingFeatureVector f{std::abs(v.area_px - d.area_px), std::abs(v.eccentricity - d.eccentricity), 0.0, 0.0};
    if (w_[2] != 0) f[2] = hausdorff_lower_bound(v.silhouette_edges, q.be_dist, d.silhouette_edges);
    if (w_[3] != 0) f[3] = hausdorff_lower_bound(v.gray_edges, q.ce_dist, d.gray_edges);
    cands.push_back({hanging_match_score(f, w_, m_), j, f});
  }
  std::sort(cands.begin(), cands.end(),
            [](const Cand& a, const Cand& b) { return a.lb < b.lb || (a.lb == b.lb && a.index < b.index); });
  const bool needs_completion = w_[2] != 0 || w_[3] != 0;
  double best = kInf;
  int arg = -1;
  for (Cand& c : cands) {
    if (arg >= 0 && c.lb > best) break;  // Φ >= lower bound > best: no later candidate can win
    double s = c.lb;
    if (needs_completion) {
      const SilhouetteFeatures& d = refs_.features[static_cast<std::size_t>(c.index)];
      if (w_[2] != 0) c.f[2] = hausdorff_complete(v.silhouette_edges, q.be_box, d.silhouette_edges, c.f[2]);
      if (w_[3] != 0) c.f[3] = hausdorff_complete(v.gray_edges, q.ce_box, d.gray_edges, c.f[3]);
      s = hanging_match_score(c.f, w_, m_);
    }
    if (arg < 0 || s < best || (s == best && c.index < arg)) best = s, arg = c.index;
  }
  return {best, arg};
}

HangingImagePrediction HangingClassifier::predict_image(const SilhouetteFeatures& view) const {
  HangingImagePrediction p;
  if (shape_) {
    p.score = kInf;
    for (const auto& [category, s] : shape_scores(view)) {
      p.category_scores[category] = s;
      if (s < p.score) p.score = s, p.category = category;
    }
    return p;
  }
  const Query q = prepare(view);
  p.score = kInf;
  for (const auto& [category, members] : by_category_) {
    const auto [score, index] = nearest(q, members);
    p.category_scores[category] = score;
    if (index >= 0 && (p.reference < 0 || score < p.score || (score == p.score && index < p.reference))) {
      p.score = score;
      p.reference = index;
    }
  }
  if (p.reference >= 0) {
    p.category = refs_.labels[static_cast<std::size_t>(p.reference)].category;
    p.reference_id = refs_.labels[static_cast<std::size_t>(p.reference)].id;
  }
  return p;
}

HangingArticlePrediction HangingClassifier::predict_article(const std::vector<SilhouetteFeatures>& views) const {
  if (views.empty()) throw Error("hanging classifier", "no views to classify");
  if (shape_) {
    // Sum of log probabilities over the views (independent views): D_c = -Σ_v log max(P(c | v), floor).
    HangingArticlePrediction p;
    for (const SilhouetteFeatures& v : views)
      for (const auto& [category, s] : shape_scores(v)) p.category_distances[category] += s;
    p.distance = kInf;
    for (const auto& [category, d] : p.category_distances)
      if (d < p.distance) p.distance = d, p.category = category;
    return p;
  }
  std::vector<Query> queries;
  for (const SilhouetteFeatures& v : views) queries.push_back(prepare(v));
  HangingArticlePrediction p;
  p.distance = kInf;
  for (const auto& [article, members] : by_article_) {
    // [Diss §3.5.1]  D(A_Q, A_D) = Σ_{q ∈ A_Q} min_{d ∈ A_D} Φ(q, d)
    double dist = 0;
    for (const Query& q : queries) dist += nearest(q, members).first;
    const std::string& category = refs_.labels[static_cast<std::size_t>(members.front())].category;
    auto it = p.category_distances.find(category);
    if (it == p.category_distances.end() || dist < it->second) p.category_distances[category] = dist;
    if (p.article < 0 || dist < p.distance) {
      p.distance = dist;
      p.article = article;
      p.category = category;
    }
  }
  return p;
}

// ---- file format ---------------------------------------------------------------------------------

namespace {

json points_to_binary(const EdgePoints& pts) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(pts.size() * 4);
  for (const cv::Point& p : pts)
    for (int v : {p.x, p.y}) {
      const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));  // little-endian int16
      bytes.push_back(static_cast<std::uint8_t>(u & 0xff));
      bytes.push_back(static_cast<std::uint8_t>(u >> 8));
    }
  return json::binary(std::move(bytes));
}

EdgePoints points_from_binary(const json& j, const std::string& where) {
  if (!j.is_binary()) throw Error(where, "edge points are not a binary field");
  const auto& bytes = j.get_binary();
  if (bytes.size() % 4 != 0) throw Error(where, "edge point data has a length that is not a multiple of 4");
  EdgePoints pts;
  pts.reserve(bytes.size() / 4);
  auto at = [&](std::size_t k) {
    return static_cast<int>(static_cast<std::int16_t>(static_cast<std::uint16_t>(bytes[k] | (bytes[k + 1] << 8))));
  };
  for (std::size_t k = 0; k < bytes.size(); k += 4) pts.emplace_back(at(k), at(k + 2));
  return pts;
}

json canny_json(const features::CannyOptions& c) {
  return {{"low_threshold", c.low_threshold}, {"high_threshold", c.high_threshold}, {"aperture", c.aperture}};
}
features::CannyOptions canny_from(const json& j, const std::string& path) {
  features::CannyOptions c;
  c.low_threshold = j.at("low_threshold").get<double>();
  c.high_threshold = j.at("high_threshold").get<double>();
  c.aperture = core::json_integer<int>(j.at("aperture"), path, "aperture");
  return c;
}

}  // namespace

void HangingClassifier::save(const std::string& path) const {
  const HangingViewOptions& v = options_.view;
  json j;
  j["format"] = kFormatName;
  j["format_version"] = kFormatVersion;
  j["test"] = shape_ ? std::string(kHangingShapeSvm) : hanging_test(options_.test).key();
  if (shape_) {
    const HangingShapeOptions& so = options_.shape;
    j["shape_options"] = {{"C", so.C},
                          {"gamma_factor", so.gamma_factor},
                          {"hog_weight", so.hog_weight},
                          {"profile_weight", so.profile_weight},
                          {"scalar_weight", so.scalar_weight},
                          {"fourier_weight", so.fourier_weight},
                          {"gray_hog_weight", so.gray_hog_weight},
                          {"size_weight", so.size_weight},
                          {"probability_floor", so.probability_floor},
                          {"binary_edges_temperature", so.binary_edges_temperature},
                          {"seed", so.seed}};
    j["shape_model"] = shape_->to_json();
  }
  j["weights"] = w_;
  j["normalisers"] = m_;
  j["percentile"] = options_.percentile;
  j["image_size"] = {image_size_.width, image_size_.height};
  j["view_options"] = {
      {"source", to_string(v.source)},
      {"normalise_distance_m", v.normalise_distance_m},
      {"silhouette",
       {{"difference_threshold", v.silhouette.difference_threshold},
        {"open_radius_px", v.silhouette.open_radius_px},
        {"close_radius_px", v.silhouette.close_radius_px},
        {"keep_largest_component", v.silhouette.keep_largest_component},
        {"border_px", v.silhouette.border_px}}},
      {"features",
       {{"silhouette_canny", canny_json(v.features.silhouette_canny)},
        {"gray_canny", canny_json(v.features.gray_canny)},
        {"gray_edges_inside_silhouette", v.features.gray_edges_inside_silhouette},
        {"gray_edge_margin_px", v.features.gray_edge_margin_px}}}};
  json refs = json::array();
  for (std::size_t i = 0; i < refs_.size(); ++i) {
    const SilhouetteFeatures& f = refs_.features[i];
    refs.push_back({{"id", refs_.labels[i].id},
                    {"article", refs_.labels[i].article},
                    {"category", refs_.labels[i].category},
                    {"area_px", f.area_px},
                    {"eccentricity", f.eccentricity},
                    {"silhouette_edges", points_to_binary(f.silhouette_edges)},
                    {"gray_edges", points_to_binary(f.gray_edges)}});
  }
  j["references"] = std::move(refs);
  const std::vector<std::uint8_t> bytes = json::to_cbor(j);
  core::write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw Error(tmp, "write failed");
  });
}

HangingClassifier HangingClassifier::load(const std::string& path) {
  const std::string text = core::read_text_file(path);  // a folder or a missing file: one line naming it
  const std::vector<std::uint8_t> bytes(text.begin(), text.end());
  json j;
  try {
    j = json::from_cbor(bytes);
  } catch (const json::exception&) {
    throw Error(path, "not a clothsense hanging model (unreadable CBOR)");
  }
  try {
    if (!j.is_object() || j.value("format", std::string()) != kFormatName)
      throw Error(path, std::string("not a clothsense hanging model (format is not \"") + kFormatName + "\")");
    const int version = core::json_integer<int>(j.at("format_version"), path, "format_version");
    if (version != kFormatVersion && version != 1)
      throw Error(path, "hanging model format_version " + std::to_string(version) + " is not supported (this build reads " +
                            std::to_string(kFormatVersion) + " and 1)");
    HangingClassifierOptions o;
    o.test = j.at("test").get<std::string>();
    o.percentile = j.at("percentile").get<double>();
    if (j.contains("shape_options")) {
      const json& so = j.at("shape_options");
      o.shape.C = so.at("C").get<double>();
      o.shape.gamma_factor = so.at("gamma_factor").get<double>();
      o.shape.hog_weight = so.at("hog_weight").get<double>();
      o.shape.profile_weight = so.at("profile_weight").get<double>();
      o.shape.scalar_weight = so.at("scalar_weight").get<double>();
      o.shape.fourier_weight = so.at("fourier_weight").get<double>();
      o.shape.gray_hog_weight = so.at("gray_hog_weight").get<double>();
      o.shape.size_weight = so.at("size_weight").get<double>();
      o.shape.probability_floor = so.at("probability_floor").get<double>();
      o.shape.binary_edges_temperature = so.at("binary_edges_temperature").get<double>();
      o.shape.seed = so.at("seed").get<std::uint64_t>();
    }
    if (auto e = o.validate()) throw Error(path, "hanging model options: " + *e);
    const json& v = j.at("view_options");
    o.view.source = hanging_silhouette_source_from_string(v.at("source").get<std::string>());
    o.view.normalise_distance_m = v.value("normalise_distance_m", 0.0);
    const json& s = v.at("silhouette");
    o.view.silhouette.difference_threshold = s.at("difference_threshold").get<double>();
    o.view.silhouette.open_radius_px = core::json_integer<int>(s.at("open_radius_px"), path, "open_radius_px");
    o.view.silhouette.close_radius_px = core::json_integer<int>(s.at("close_radius_px"), path, "close_radius_px");
    o.view.silhouette.keep_largest_component = s.at("keep_largest_component").get<bool>();
    o.view.silhouette.border_px = core::json_integer<int>(s.at("border_px"), path, "border_px");
    const json& fo = v.at("features");
    o.view.features.silhouette_canny = canny_from(fo.at("silhouette_canny"), path);
    o.view.features.gray_canny = canny_from(fo.at("gray_canny"), path);
    o.view.features.gray_edges_inside_silhouette = fo.at("gray_edges_inside_silhouette").get<bool>();
    o.view.features.gray_edge_margin_px =
        core::json_integer<int>(fo.at("gray_edge_margin_px"), path, "gray_edge_margin_px");
    const cv::Size size(core::json_integer<int>(j.at("image_size").at(0), path, "image_size[0]"),
                        core::json_integer<int>(j.at("image_size").at(1), path, "image_size[1]"));
    HangingDataset refs;
    for (const json& r : j.at("references")) {
      HangingViewLabel l{r.at("id").get<std::string>(), core::json_integer<int>(r.at("article"), path, "article"),
                         r.at("category").get<std::string>()};
      SilhouetteFeatures f;
      f.image_size = size;
      f.area_px = r.at("area_px").get<double>();
      f.eccentricity = r.at("eccentricity").get<double>();
      f.silhouette_edges = points_from_binary(r.at("silhouette_edges"), path + " reference " + l.id);
      f.gray_edges = points_from_binary(r.at("gray_edges"), path + " reference " + l.id);
      refs.labels.push_back(std::move(l));
      refs.features.push_back(std::move(f));
      refs.color_files.emplace_back();
      refs.background_files.emplace_back();
    }
    const auto m = j.at("normalisers").get<std::vector<double>>();
    if (m.size() != kHangingFeatureCount) throw Error(path, "normalisers must have 4 values");
    if (is_hanging_shape_method(o.test)) {
      if (!j.contains("shape_model")) throw Error(path, "hanging model of test shape_svm has no \"shape_model\"");
      return HangingClassifier(std::move(refs), o, HangingFeatureVector{m[0], m[1], m[2], m[3]},
                               std::make_shared<const detail::HangingShapeModel>(
                                   detail::HangingShapeModel::from_json(j.at("shape_model"), path)));
    }
    return HangingClassifier(std::move(refs), o, HangingFeatureVector{m[0], m[1], m[2], m[3]});
  } catch (const json::exception& e) {
    throw Error(path, std::string("malformed hanging model: ") + e.what());
  }
}

}  // namespace clothsense::classification
