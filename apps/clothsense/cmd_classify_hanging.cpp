// clothsense classify hanging train|eval|predict: the hanging-garment classifier of [Diss §3.3.1,
// §3.5.1] on files (a `hanging` dataset folder, or the colour images of one article's views).

#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "clothsense/classification/hanging_classifier.hpp"
#include "clothsense/classification/hanging_evaluation.hpp"
#include "clothsense/classification/hanging_protocols.hpp"
#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/image_file.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {

namespace cls = clothsense::classification;
using nlohmann::json;

struct ClassifyHangingArgs {
  std::string data, model, out, test, preset = "default", source = "background_subtraction", background, camera;
  std::vector<std::string> images, depths;
  double percentile = 0.95, normalise_distance_m = 0;
  bool quiet = false;
};

void emit(const json& j, const std::string& out) {
  const std::string text = j.dump(2) + "\n";
  if (!out.empty()) core::write_text_file(out, text);
  std::fputs(text.c_str(), stdout);
}

cls::HangingViewOptions view_options(const ClassifyHangingArgs& a) {
  cls::HangingViewOptions v;
  v.source = cls::hanging_silhouette_source_from_string(a.source);
  v.normalise_distance_m = a.normalise_distance_m;
  return v;
}

json scores_json(const std::map<std::string, double>& m) {
  json j = json::object();
  for (const auto& [k, v] : m) j[k] = v;
  return j;
}

int run_train(const ClassifyHangingArgs& args) {
  cls::HangingClassifierOptions o = args.preset == "diss" ? cls::HangingClassifierOptions::diss() : cls::HangingClassifierOptions{};
  o.view = view_options(args);
  if (!args.test.empty()) o.test = args.test;
  o.percentile = args.percentile;
  if (auto e = o.validate()) throw Error("classify hanging train", *e);
  const auto progress = progress_bar(args.quiet);
  cls::HangingDataset data = cls::load_hanging_dataset(args.data, o.view, progress);
  const cls::HangingClassifier model(std::move(data), o, progress);
  end_progress();
  model.save(args.model);
  const auto& m = model.normalisers();
  emit({{"model", args.model},
        {"references", model.references().size()},
        {"test", cls::is_hanging_shape_method(o.test) ? o.test : cls::hanging_test(o.test).key()},
        {"weights", model.weights()},
        {"normalisers", m},
        {"image_size", {model.image_size().width, model.image_size().height}}},
       "");
  return 0;
}

/// Each category's rate and their mean.
json rates_json(const cls::HangingEvaluation::Counts& m) {
  json j = json::object();
  double sum = 0;
  for (const auto& [c, r] : m) {
    j[c] = static_cast<double>(r.first) / r.second;
    sum += j[c].get<double>();
  }
  j["mean"] = m.empty() ? 0.0 : sum / static_cast<double>(m.size());
  return j;
}

int run_eval(const ClassifyHangingArgs& args) {
  const cls::HangingClassifier model = cls::HangingClassifier::load(args.model);
  const auto progress = progress_bar(args.quiet);
  const cls::HangingDataset data = cls::load_hanging_dataset(args.data, model.options().view, progress);
  const cls::HangingEvaluation e = cls::evaluate_hanging(model, data, progress);
  end_progress();
  emit({{"model", args.model},
        {"data", args.data},
        {"test", model.options().test},
        {"views", data.size()},
        {"articles", e.articles},
        {"single_view", rates_json(e.single_view)},
        {"multi_view", rates_json(e.multi_view)}},
       args.out);
  return 0;
}

/// View i of the predict command: its colour image, the shared background, and its depth when given.
cls::HangingViewImages read_view(const ClassifyHangingArgs& args, std::size_t i, const cv::Mat& background) {
  const std::string& path = args.images[i];
  cls::HangingViewImages view;
  view.color = core::read_image_file(path, cv::IMREAD_COLOR);
  core::check_sensor_image_size(view.color, path);
  view.background = background;
  if (!args.depths.empty()) {
    const core::CameraInfo cam = core::read_camera_json(args.camera);
    view.depth_m = core::read_depth_png(args.depths[i], cam.depth_scale);
    view.fx = cam.camera.fx, view.cx = cam.camera.cx, view.cy = cam.camera.cy;
  }
  return view;
}

int run_predict(const ClassifyHangingArgs& args) {
  const cls::HangingClassifier model = cls::HangingClassifier::load(args.model);
  cv::Mat background;
  if (!args.background.empty()) {
    background = core::read_image_file(args.background, cv::IMREAD_COLOR);
  }
  if (!args.depths.empty() && args.depths.size() != args.images.size())
    throw Error("classify hanging predict", "give one --depth per image (" + std::to_string(args.images.size()) + ")");
  if (!args.depths.empty() && args.camera.empty()) throw Error("classify hanging predict", "--depth needs --camera");
  std::vector<features::SilhouetteFeatures> views;
  json per_view = json::array();
  for (std::size_t i = 0; i < args.images.size(); ++i) {
    const std::string& path = args.images[i];
    const cls::HangingViewImages view = read_view(args, i, background);
    try {
      views.push_back(model.view_features(view));
    } catch (const Error& e) {
      throw Error(path, e.what());
    }
    if (views.back().empty()) {
      per_view.push_back({{"image", path}, {"category", nullptr}, {"note", "no garment found in the view"}});
      views.pop_back();
      continue;
    }
    const auto p = model.predict_image(views.back());
    per_view.push_back({{"image", path},
                        {"category", p.category},
                        {"nearest_reference", p.reference_id},
                        {"score", p.score},
                        {"category_scores", scores_json(p.category_scores)}});
  }
  json j = {{"model", args.model}, {"test", model.options().test}, {"views", per_view}};
  if (views.empty()) {
    j["category"] = nullptr;
    j["note"] = "no garment found in any view";
  } else {
    const auto a = model.predict_article(views);
    j["category"] = a.category;
    j["nearest_article"] = a.article;
    j["distance"] = a.distance;
    j["category_distances"] = scores_json(a.category_distances);
  }
  emit(j, args.out);
  return 0;
}

CLI::App* add_train(CLI::App* sub, ClassifyHangingArgs& args) {
  CLI::App* train = sub->add_subcommand("train", "Build a model from a labelled `hanging` dataset folder (index.json).");
  train->add_option("--data", args.data, "dataset folder with index.json (e.g. from 'clothsense simulate hanging')")->required();
  train->add_option("--model", args.model, "model file to write (CBOR, format version 2)")->required();
  add_preset_option(train, args.preset, "the shape SVM, the best measured on unseen articles; diss: Combo A");
  train->add_option("--test", args.test,
                    "method: shape_svm (default; ours: silhouette shape descriptor, one RBF SVM per category plus the "
                    "Binary Edges 1-NN term, views fused by summed log probabilities) or a test of [Diss Table 3.3]: "
                    "area, eccentricity, binary_edges, canny_edges, combo_a (--preset diss), combo_b, combo_c, combo_d");
  train->add_option("--percentile", args.percentile, "m_i = this percentile of f_i over the training pairs (default 0.95)")
      ->check(CLI::Range(0.0, 1.0));
  train->add_option("--silhouette", args.source,
                    "silhouette source: background_subtraction ([Diss], default) or ground_truth_mask (the dataset's true mask)");
  train->add_option("--normalise-distance", args.normalise_distance_m,
                    "beyond [Diss]: rescale every view to this camera distance [m] using its depth image (0 = off, [Diss])")
      ->check(in_range(0, 10));
  train->add_flag("--quiet", args.quiet, "no progress bar");
  return train;
}

CLI::App* add_eval(CLI::App* sub, ClassifyHangingArgs& args) {
  CLI::App* eval = sub->add_subcommand(
      "eval", "Score a model on a labelled dataset folder: image 1-NN of every view and article 1-NN with all views.");
  eval->add_option("--data", args.data, "dataset folder with index.json (other articles than the model's, to be fair)")->required();
  eval->add_option("--model", args.model, "model file from 'classify hanging train'")->required();
  eval->add_option("--out", args.out, "also write the JSON report to this file");
  eval->add_flag("--quiet", args.quiet, "no progress bar");
  return eval;
}

CLI::App* add_predict(CLI::App* sub, ClassifyHangingArgs& args) {
  CLI::App* predict = sub->add_subcommand(
      "predict", "Classify one article from the colour images of its views; prints the category and scores as JSON.");
  predict->add_option("--model", args.model, "model file from 'classify hanging train'")->required();
  predict->add_option("images", args.images, "colour images of the article's views (one or more)")->required();
  predict->add_option("--background", args.background,
                      "image of the empty scene for background subtraction (default: the plain backdrop from the border)");
  predict->add_option("--depth", args.depths,
                      "16-bit depth PNG of each image, in the same order (needed by models trained with --normalise-distance)");
  predict->add_option("--camera", args.camera, "camera.json of the images (with --depth)");
  predict->add_option("--out", args.out, "also write the JSON to this file");
  return predict;
}

}  // namespace

Command register_classify_hanging(CLI::App& app) {
  auto args = std::make_shared<ClassifyHangingArgs>();
  CLI::App* sub = group_command(app, "classify").add_subcommand(
      "hanging",
      "Classify a garment hanging from the robot by its silhouettes [Diss §3.3.1]: area, eccentricity and the\n"
      "Hausdorff distances of Canny edges, combined as Φ = Σ w_i f_i / m_i [Diss Eq. 3.1] with the weights of one\n"
      "test of [Diss Table 3.3]; 1-NN for one view, the multi-view article distance of [Diss §3.5.1] for several.");
  sub->require_subcommand(1);
  CLI::App* train = add_train(sub, *args);
  CLI::App* eval = add_eval(sub, *args);
  CLI::App* predict = add_predict(sub, *args);
  auto run = [args, train, eval, predict]() -> int {
    if (train->parsed()) return run_train(*args);
    if (eval->parsed()) return run_eval(*args);
    if (predict->parsed()) return run_predict(*args);
    return 2;
  };
  return {sub, run};
}

}  // namespace clothsense::app
