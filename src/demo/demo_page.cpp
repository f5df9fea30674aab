// `clothsense demo`: report.json and the self-contained page index.html (demo_page.hpp).

#include "demo_page.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clothsense/report/html_page.hpp"
#include "clothsense/report/plot.hpp"
#include "clothsense/report/report.hpp"
#include "clothsense/version.hpp"

using nlohmann::json;

namespace clothsense::demo {

using namespace clothsense::report;  // Report, markdown_table, percent, fixed, plots, statistics

namespace {

json num(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json nums(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(num(x));
  return a;
}

/// kind: 0 hanging, 1 lying ([Diss] settings), 2 lying (*), 3 lying baseline ([Diss] settings), 4 baseline (*),
/// 5 the outline SVM
int count_correct(const std::vector<DemoItem>& items, int kind, int* total) {
  int ok = 0, n = 0;
  for (const DemoItem& it : items) {
    if (!it.isolated) continue;
    ++n;
    const std::string& p = kind == 0   ? it.hanging_predicted
                           : kind == 1 ? it.lying_predicted
                           : kind == 2 ? it.lying_improved
                           : kind == 3 ? it.lying_predicted_baseline
                           : kind == 4 ? it.lying_improved_baseline
                                       : it.lying_outline;
    if (p == (kind == 0 ? it.true_category : it.true_lying_category)) ++ok;
  }
  *total = n;
  return ok;
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? s / n : std::nan("");
}

std::string mark(bool ok) {
  return ok ? "right" : "WRONG";
}

/// The page carries every image inline: camera images are scaled down to the width they are shown at (area
/// averaging, which also removes most of the sensor noise PNG cannot compress), keeping the page a few MB.
cv::Mat shrink(const cv::Mat& m, int max_width) {
  if (m.empty() || m.cols <= max_width) return m;
  cv::Mat out;
  cv::resize(m, out,
             cv::Size(max_width, std::max(1, static_cast<int>(std::lround(double(m.rows) * max_width / m.cols)))), 0, 0,
             cv::INTER_AREA);
  return out;
}
std::vector<cv::Mat> shrink(const std::vector<cv::Mat>& v, int max_width) {
  std::vector<cv::Mat> out;
  for (const cv::Mat& m : v) out.push_back(shrink(m, max_width));
  return out;
}

json options_json(const DemoOptions& o) {
  return {{"garments", o.garments},
          {"rest_spacing_m", o.rest_spacing_m},
          {"texture_px_per_m", o.texture_px_per_m},
          {"size_scale", o.size_scale},
          {"settle_max_time_s", o.settle_max_time_s},
          {"training_articles_per_category", o.training_articles},
          {"hanging_training_grasps", o.hanging_training_grasps},
          {"hanging_query_grasps", o.hanging_query_grasps},
          {"lying_instances", o.lying_instances},
          {"unfolding_max_pulls", o.unfolding_max_pulls},
          {"unfolding_rest_spacing_m", o.unfolding_rest_spacing_m},
          {"hold_phase_s", o.hold_phase_s},
          {"hold_keyframe_dt_s", o.hold_keyframe_dt_s}};
}

json training_json(const TrainedClassifiers& c) {
  json seeds = json::array();
  for (std::uint64_t s : c.garment_seeds) seeds.push_back(s);
  return {{"hanging_categories", c.hanging_categories}, {"lying_categories", c.lying_categories},
          {"hanging_reference_views", c.hanging_views}, {"hanging_test", c.hanging->options().test},
          {"lying_articles", c.lying_articles},         {"lying_instances_per_article", c.lying_instances},
          {"skin_detector_skin_pixels", c.skin_pixels}, {"garment_seeds", seeds},
          {"shares_a_seed_with_the_pile", false}};
}

json isolation_json(const IsolationOutcome& is, const std::vector<DemoItem>& items) {
  json rounds = json::array();
  for (const IsolationRoundRecord& r : is.rounds)
    rounds.push_back({{"event", r.round},
                      {"attempts", r.attempts},
                      {"loop_said_extracted", r.extracted},
                      {"garments_lifted", r.lifted},
                      {"estimated_height_m", r.estimated_height_m}});
  int isolated = 0;
  for (const DemoItem& it : items) isolated += it.isolated;
  return {{"items", static_cast<int>(items.size())},
          {"isolated", isolated},
          {"left_on_table", is.left_on_table},
          {"cleared", is.left_on_table.empty()},
          {"stop_reason", is.stop_reason},
          {"loop_rounds", is.loop_rounds},
          {"attempts", is.attempts},
          {"multi_picks", is.multi_picks},
          {"false_success", is.false_success},
          {"missed_extractions", is.missed},
          {"extraction_order", is.extraction_order},
          {"events", rounds}};
}

json item_json(const DemoRun& run, const DemoItem& it) {
  json e = {{"garment", it.garment},
            {"true_category", it.true_category},
            {"true_lying_category", it.true_lying_category},
            {"garment_seed", it.garment_seed},
            {"isolated", it.isolated}};
  if (it.isolated) {
    e["isolation_event"] = it.isolation_round;
    e["attempts"] = it.attempts;
    e["hanging"] = {{"predicted", it.hanging_predicted},
                    {"correct", it.hanging_predicted == it.true_category},
                    {"view_predictions", it.hanging_view_predictions}};
    const auto hit = run.hanging.find(it.garment);
    if (hit != run.hanging.end()) {
      json d = json::object();
      for (const auto& [k, v] : hit->second.category_distances) d[k] = num(v);
      e["hanging"]["category_distances"] = d;
    }
    e["lying"] = {{"predicted_lcsh", it.lying_predicted},
                  {"predicted_lch", it.lying_predicted_lch},
                  {"predicted_baseline", it.lying_predicted_baseline},
                  {"correct", it.lying_predicted == it.true_lying_category},
                  {"improved_lcsh", it.lying_improved},
                  {"improved_baseline", it.lying_improved_baseline},
                  {"improved_correct", it.lying_improved == it.true_lying_category},
                  {"outline_svm", it.lying_outline},
                  {"outline_svm_correct", it.lying_outline == it.true_lying_category}};
  }
  if (it.unfolded) {
    const UnfoldOutcome& u = run.unfolding.at(it.garment);
    e["unfolding"] = {{"pulls", static_cast<int>(u.run.pulls.size())},
                      {"stop_reason", u.run.stop_reason},
                      {"pc_flat_mu_m", u.pc_flat_mu_m},
                      {"pc_flat_after_phase1", num(u.run.pc_flat_after_phase1)},
                      {"pc_flat_curve", nums(u.pc_flat_curve)},
                      {"coverage_m2_curve", nums(u.coverage_curve)},
                      {"normalised_coverage_curve", nums(u.nc_curve)},
                      {"initial_pc_flat", num(u.run.initial_pc_flat)},
                      {"final_pc_flat", num(u.run.final_pc_flat)}};
  }
  return e;
}

json summary_json(const std::vector<DemoItem>& items) {
  int isolated = 0;
  for (const DemoItem& it : items) isolated += it.isolated;
  int nh = 0, nl = 0;
  const int ch = count_correct(items, 0, &nh), cl = count_correct(items, 1, &nl);
  return {{"isolated", isolated},
          {"items", static_cast<int>(items.size())},
          {"hanging_correct", ch},
          {"hanging_classified", nh},
          {"lying_correct", cl},
          {"lying_classified", nl},
          {"lying_correct_improved", count_correct(items, 2, &nl)},
          {"lying_baseline_correct", count_correct(items, 3, &nl)},
          {"lying_baseline_correct_improved", count_correct(items, 4, &nl)},
          {"lying_outline_correct", count_correct(items, 5, &nl)}};
}

json tracking_json(const DemoRun& run) {
  if (run.tracking) {
    const TrackingOutcome& t = *run.tracking;
    return {{"garment", run.shirt},
            {"garment_category", t.garment_category},
            {"garment_was_isolated", run.shirt_isolated},
            {"mesh_created", t.mesh_created},
            {"vertices", t.vertices},
            {"frames", t.frames},
            {"lost_frames", t.lost_frames},
            {"phases", t.phases},
            {"surface_rms_mm", nums(t.surface_error_mm)},
            {"surface_rms_mm_mean", num(mean_of(t.surface_error_mm))},
            {"visible_fraction", nums(t.visible_fraction)},
            {"garment_taken_for_skin", t.garment_taken_for_skin},
            {"true_mask",
             {{"surface_rms_mm", nums(t.surface_error_true_mask_mm)},
              {"surface_rms_mm_mean", num(mean_of(t.surface_error_true_mask_mm))},
              {"lost_frames", t.lost_frames_true_mask}}}};
  } else {
    return {{"garment", -1}, {"note", "the pile held no shirt"}};
  }
}

}  // namespace

json report_json(const DemoRun& run, const std::vector<DemoItem>& items) {
  const DemoOptions& o = run.options;
  json j;
  j["format"] = "clothsense-demo-report";
  j["format_version"] = 1;
  j["clothsense_version"] = kVersion;
  j["seed"] = o.seed;
  j["options"] = options_json(o);
  j["training"] = training_json(run.classifiers);
  j["isolation"] = isolation_json(run.isolation, items);
  json ji = json::array();
  for (const DemoItem& it : items) ji.push_back(item_json(run, it));
  j["items"] = ji;
  j["summary"] = summary_json(items);
  j["tracking"] = tracking_json(run);
  return j;
}

namespace {

void page_intro(HtmlPage& page, const DemoRun& run, const std::vector<DemoItem>& items, const json& report) {
  const DemoOptions& o = run.options;
  const json& s = report.at("summary");
  std::ostringstream intro;
  intro << "The whole process of [Diss] Fig. 1.1 in the simulated laundry cell (seed " << o.seed << "): a pile of "
        << items.size() << " garments is taken apart one item at a time (stereo, graph-based segmentation and bobbing, "
        << "[Diss] §3.2); each isolated item is classified while hanging, from several views by re-grasping ([Diss] "
        << "§3.5.1), and again lying on the table (L-C-S-H, [Diss] §3.3); cloth-type items are flattened by the "
        << "unfolding planner ([Diss] ch. 4); and a shirt is held up by two hands while the mesh tracker follows its "
        << "shape ([Diss] ch. 5). The classifiers were trained a minute earlier on a small generated set of other "
        << "articles (other seeds; never the pile's own items). The robot isolated " << s.at("isolated").get<int>()
        << " of " << s.at("items").get<int>() << " items; hanging classification was right for "
        << s.at("hanging_correct").get<int>() << " of " << s.at("hanging_classified").get<int>()
        << ", lying classification (L-C-S-H) for " << s.at("lying_correct").get<int>() << " of "
        << s.at("lying_classified").get<int>() << " with [Diss]'s SVM settings and "
        << s.at("lying_correct_improved").get<int>() << " with unit-free gamma and balanced C (*), and "
        << s.at("lying_outline_correct").get<int>()
        << " by the outline SVM (ours, the best measured in the lying experiment). Wrong predictions are shown as wrong.";
  page.paragraph(intro.str());
  page.paragraph(
      "Where this run takes shortcuts a real robot would not: after the isolation loop has lifted an item out of the "
      "pile (in the pile's own simulated world), the hanging views, each re-grasp and the lying instances are fresh "
      "simulations of the same article in worlds of their own (seeded grasp points; flat, then dropped), and the "
      "washcloth is unfolded as a finer model of the same article started folded over the table corner ([Diss] "
      "§4.4.3's hardest start). The hanging classifier knows the washcloth's category (cloth) besides [Diss] §3.5's "
      "garments. Garments other than the washcloth are scaled to 60% of adult size so that the pile fits the "
      "overhead view.");
}

void page_items_table(HtmlPage& page, const std::vector<DemoItem>& items) {
  // --- summary table
  std::vector<std::vector<std::string>> rows;
  for (const DemoItem& it : items) {
    std::vector<std::string> r = {std::to_string(it.garment + 1), it.true_category};
    if (!it.isolated) {
      r.insert(r.end(), {"no (left on the table)", "", "", "", "", "", ""});
    } else {
      r.push_back("yes, " + std::to_string(it.attempts) + (it.attempts == 1 ? " attempt" : " attempts"));
      r.push_back(it.hanging_predicted + " (" + mark(it.hanging_predicted == it.true_category) + ")");
      r.push_back(it.true_lying_category);
      r.push_back(it.lying_predicted + " (" + mark(it.lying_predicted == it.true_lying_category) + ")");
      r.push_back(it.lying_improved + " (" + mark(it.lying_improved == it.true_lying_category) + ")");
      r.push_back(it.lying_outline + " (" + mark(it.lying_outline == it.true_lying_category) + ")");
      r.push_back(it.unfolded ? fixed(100 * it.pc_flat_curve.front(), 1) + "% → " +
                                    fixed(100 * it.pc_flat_curve.back(), 1) + "% flat"
                              : "");
    }
    rows.push_back(r);
  }
  page.heading("Items: true and predicted category");
  page.table({"item", "true category", "isolated", "hanging: predicted", "true lying category",
              "lying L-C-S-H, [Diss] settings", "lying L-C-S-H (*)", "lying outline SVM", "flattened"},
             rows);
}

void page_training(HtmlPage& page, const DemoRun& run) {
  const DemoOptions& o = run.options;
  // --- training
  const TrainedClassifiers& c = run.classifiers;
  page.heading("1. Training the classifiers");
  page.paragraph(
      "Hanging: " + std::to_string(c.hanging_views) + " reference views of " + std::to_string(o.training_articles) +
      " article(s) per category (" + std::to_string(o.hanging_training_grasps) + " grasp(s) x 2 views each), test " +
      c.hanging->options().test + " of [Diss] Table 3.3. Lying: L-C-S-H and the SVM baseline on " +
      std::to_string(c.lying_articles) + " articles x " + std::to_string(c.lying_instances) +
      " instances (1 flat + drops), local+global features (534 values). [Diss] trained on 30 hanging "
      "articles x 20 views and 202 lying articles x 5 instances; this set is far smaller, so expect mistakes.");
  if (!c.examples.empty()) page.image(shrink(c.examples, 960), "One training view per hanging category.", 960);
}

void page_isolation(HtmlPage& page, const DemoRun& run, const std::vector<DemoItem>& items) {
  // --- isolation
  const IsolationOutcome& is = run.isolation;
  page.heading("2. Isolating the items from the pile");
  page.paragraph("Loop stopped: " + is.stop_reason + "; " + std::to_string(is.attempts) + " bobbing attempts in " +
                 std::to_string(is.loop_rounds) + " rounds; " + std::to_string(is.multi_picks) +
                 " grasps lifted more than one item; " + std::to_string(is.false_success) + " false successes; " +
                 std::to_string(is.missed) + " missed extractions; " + std::to_string(is.left_on_table.size()) +
                 " item(s) left on the table.");
  if (!is.pile_overhead.empty())
    page.image(shrink(is.pile_overhead, 480), "The pile seen by the left overhead camera.", 640);
  std::vector<std::vector<std::string>> irows;
  for (const IsolationRoundRecord& r : is.rounds) {
    std::string lifted;
    for (int g : r.lifted)
      lifted += (lifted.empty() ? "" : ", ") + std::to_string(g + 1) + " (" +
                items[static_cast<std::size_t>(g)].true_category + ")";
    irows.push_back({std::to_string(r.round + 1), std::to_string(r.attempts), r.extracted ? "yes" : "no",
                     lifted.empty() ? "nothing" : lifted, fixed(100 * r.estimated_height_m, 1) + " cm"});
  }
  page.table({"extraction", "attempts", "frame differencing said extracted", "item(s) actually lifted",
              "estimated grasp height"},
             irows);
  for (const IsolationRoundRecord& r : is.rounds) {
    std::vector<cv::Mat> im = {r.overhead, r.analysis};
    std::vector<std::string> cap = {"overhead before", "top region + grasp point"};
    if (!r.side.empty()) {
      im.push_back(r.side);
      cap.push_back("lifted item, side camera");
    }
    page.raw("<p>Extraction " + std::to_string(r.round + 1) + ":</p>");
    page.image_row(shrink(im, 300), cap, 300);
  }
}

void page_hanging(HtmlPage& page, const DemoRun& run, const std::vector<DemoItem>& items) {
  // --- hanging
  page.heading("3. Classifying each item hanging (multi-view by re-grasping)");
  for (const auto& [g, h] : run.hanging) {
    const DemoItem& it = items[static_cast<std::size_t>(g)];
    page.paragraph("Item " + std::to_string(g + 1) + " (" + it.true_category + "): predicted " + h.predicted +
                   " from " + std::to_string(h.view_predictions.size()) + " views — " +
                   mark(h.predicted == it.true_category) + ".");
    if (!h.strip.empty())
      page.image(shrink(h.strip, 960), "Views of item " + std::to_string(g + 1) + " with the single-view 1-NN of each.",
                 960);
  }
}

void page_lying(HtmlPage& page, const DemoRun& run, const std::vector<DemoItem>& items) {
  // --- lying
  page.heading("4. Classifying each item lying on the table (L-C-S-H)");
  std::vector<std::vector<std::string>> lrows;
  for (const auto& [g, l] : run.lying) {
    const DemoItem& it = items[static_cast<std::size_t>(g)];
    lrows.push_back({std::to_string(g + 1), it.true_lying_category,
                     l.predicted + " (" + mark(l.predicted == it.true_lying_category) + ")", l.predicted_lch,
                     l.predicted_baseline, l.improved + " (" + mark(l.improved == it.true_lying_category) + ")",
                     l.improved_lch, l.improved_baseline, l.outline + " (" + mark(l.outline == it.true_lying_category) + ")"});
  }
  page.paragraph(
      "[Diss] settings: libsvm defaults (C = 1, gamma = 1/d). (*): gamma = 1/(d var) and class-balanced C, "
      "the lying experiment's variant; on a training set this small [Diss]'s gamma makes every RBF kernel "
      "nearly zero, so each SVM tends to answer its majority class. Outline SVM (ours, not in [Diss]): each "
      "instance's outline turned upright, its HOG, profiles, Fourier magnitudes, inner edges and size in metres, one "
      "RBF SVM per category; the best method of the lying experiment.");
  page.table({"item", "true", "L-C-S-H", "L-C-H", "SVM baseline", "L-C-S-H (*)", "L-C-H (*)", "baseline (*)",
              "outline SVM"},
             lrows);
  for (const auto& [g, l] : run.lying) {
    std::vector<std::string> cap;
    for (std::size_t i = 0; i < l.images.size(); ++i) cap.push_back(i == 0 ? "flat" : "dropped " + std::to_string(i));
    page.raw("<p>Item " + std::to_string(g + 1) + " on the table:</p>");
    page.image_row(shrink(l.images, 240), cap, 240);
  }
}

void page_unfolding(HtmlPage& page, const DemoRun& run) {
  const DemoOptions& o = run.options;
  // --- unfolding
  page.heading("5. Flattening the cloth-type items");
  if (run.unfolding.empty()) page.paragraph("No cloth-type item was isolated, so nothing was flattened.");
  for (const auto& [g, u] : run.unfolding) {
    page.paragraph("Item " + std::to_string(g + 1) + ": " + std::to_string(u.run.pulls.size()) + " pulls (limit " +
                   std::to_string(o.unfolding_max_pulls) + "), stopped: " + u.run.stop_reason + "; PC_flat (mu = " +
                   fixed(1000 * u.pc_flat_mu_m, 1) + " mm) " + fixed(100 * u.pc_flat_curve.front(), 1) + "% → " +
                   fixed(100 * u.pc_flat_curve.back(), 1) + "% ([Diss]: 95.57% after 49 pulls).");
    page.image_row(shrink({u.before, u.plan, u.after}, 300), {"before", "planner's first phase-2 view", "after"}, 300);
    LineChart chart;
    chart.title = "Item " + std::to_string(g + 1) + ": flatness and normalised coverage per pull";
    chart.x_label = "pull";
    chart.y_label = "fraction";
    LineSeries a{"PC_flat", {}, u.pc_flat_curve}, b{"normalised coverage", {}, {}};
    for (std::size_t k = 0; k < u.pc_flat_curve.size(); ++k) a.x.push_back(static_cast<double>(k));
    for (std::size_t k = 0; k < u.nc_curve.size(); ++k)
      if (std::isfinite(u.nc_curve[k])) {
        b.x.push_back(static_cast<double>(k));
        b.y.push_back(u.nc_curve[k]);
      }
    chart.series = {a};
    if (!b.x.empty()) chart.series.push_back(b);
    page.image(draw_line_chart(chart),
               "PC_flat [Diss Eq. 4.4] and SoftGym's normalised coverage after each pull (0 = start).", 640);
  }
}

void page_tracking(HtmlPage& page, const DemoRun& run) {
  // --- tracking
  page.heading("6. Holding a shirt up and tracking its shape");
  if (!run.tracking) {
    page.paragraph("The pile held no shirt, so nothing was tracked.");
  } else {
    const TrackingOutcome& t = *run.tracking;
    page.paragraph(
        "Item " + std::to_string(run.shirt + 1) + " (" + t.garment_category + ")" +
        (run.shirt_isolated ? "" : " — not isolated by the robot, taken from the pile") +
        " held by its top corners and moved (translate, scale, in-plane and out-of-plane rotation, release "
        "and regrasp). Tracker S+D+C+B with the dense energy (optical flow for every vertex, point-to-plane depth, "
        "as-rigid-as-possible; beyond [Diss]); mesh of " +
        std::to_string(t.vertices) + " vertices; " + std::to_string(t.frames) + " frames, " +
        std::to_string(t.lost_frames) + " marked lost; mean RMS distance of the vertices to the true surface " +
        fixed(mean_of(t.surface_error_mm), 1) +
        " mm. The skin detector (trained on rendered hands, then shown the first frame's centre as garment — "
        "beyond [Diss]) took " +
        fixed(100 * t.garment_taken_for_skin, 1) +
        "% of the garment's true pixels for skin; where that is "
        "large (a skin-coloured garment) [Diss]'s segmentation removes part of the garment and the tracker may "
        "lose it (see the overlays). "
        "Beside it, the same tracker fed the world's true garment mask: mean " +
        fixed(mean_of(t.surface_error_true_mask_mm), 1) + " mm, " + std::to_string(t.lost_frames_true_mask) +
        " frames lost.");
    std::vector<std::string> cap;
    for (std::size_t k = 0; k < t.overlay_frames.size(); ++k) {
      const int f = t.overlay_frames[k];
      cap.push_back("frame " + std::to_string(f) + " (" + t.phases[static_cast<std::size_t>(f)] + ")");
    }
    if (!t.overlays.empty()) {
      page.raw("<p>Tracked mesh with [Diss]'s segmentation (blue; red = frame marked lost):</p>");
      page.image_row(shrink(t.overlays, 300), cap, 300);
    }
    if (t.overlays_true_mask.size() == t.overlays.size() && !t.overlays_true_mask.empty()) {
      page.raw("<p>The same tracker fed the true garment mask (green):</p>");
      page.image_row(shrink(t.overlays_true_mask, 300), cap, 300);
    }
    LineChart chart;
    chart.title = "Tracked mesh against the true surface";
    chart.x_label = "frame";
    chart.y_label = "RMS distance [mm]";
    LineSeries e{"S+D+C+B, [Diss] segmentation", {}, {}};
    for (std::size_t k = 0; k < t.surface_error_mm.size(); ++k)
      if (std::isfinite(t.surface_error_mm[k])) {
        e.x.push_back(static_cast<double>(k));
        e.y.push_back(t.surface_error_mm[k]);
      }
    LineSeries et{"S+D+C+B, true garment mask", {}, {}};
    for (std::size_t k = 0; k < t.surface_error_true_mask_mm.size(); ++k)
      if (std::isfinite(t.surface_error_true_mask_mm[k])) {
        et.x.push_back(static_cast<double>(k));
        et.y.push_back(t.surface_error_true_mask_mm[k]);
      }
    chart.series = {e};
    if (!et.x.empty()) chart.series.push_back(et);
    if (!e.x.empty())
      page.image(draw_line_chart(chart),
                 "Per frame: RMS over the vertices of the distance to the nearest point of the true garment surface.",
                 640);
  }
}

void page_timings(HtmlPage& page, const json& report) {
  // --- timings
  page.heading("Timings");
  std::vector<std::vector<std::string>> trows;
  if (report.contains("timing_s"))
    for (const auto& [k, v] : report.at("timing_s").items())
      trows.push_back({k, v.is_number() ? fixed(v.get<double>(), k == "tracking_fps" ? 2 : 1) : v.dump()});
  page.table({"stage", "wall time [s] (tracking_fps: frames per second)"}, trows);
  page.paragraph("clothsense " + std::string(kVersion) + ". The same figures are in report.json beside this page.");
}

}  // namespace

std::string render_page(const DemoRun& run, const std::vector<DemoItem>& items, const json& report) {
  const DemoOptions& o = run.options;
  HtmlPage page("clothsense demo: one robot, one laundry pile (seed " + std::to_string(o.seed) + ")");
  page.raw(
      "<script>window.addEventListener('load',function(){var n=0;document.querySelectorAll('img').forEach("
      "function(i){if(i.complete&&i.naturalWidth>0)n++;});document.body.setAttribute('data-images-rendered',"
      "String(n));});</script>\n");
  page_intro(page, run, items, report);
  page_items_table(page, items);
  page_training(page, run);
  page_isolation(page, run, items);
  page_hanging(page, run, items);
  page_lying(page, run, items);
  page_unfolding(page, run);
  page_tracking(page, run);
  page_timings(page, report);
  return page.str();
}

}  // namespace clothsense::demo
