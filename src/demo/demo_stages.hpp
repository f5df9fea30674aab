#pragma once
/// \file demo_stages.hpp
/// The stages of `clothsense demo` (demo.hpp), one function each, so that each can be run and tested on its own.
/// Every stage is deterministic for a given seed. Stage sources: src/demo/demo_*.cpp. Private to src/demo (and its
/// tests).

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "clothsense/classification/hanging_classifier.hpp"
#include "clothsense/classification/lcsh_model.hpp"
#include "clothsense/classification/lying_shape_classifier.hpp"
#include "clothsense/core/progress.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/demo/demo.hpp"
#include "clothsense/features/low_level.hpp"
#include "clothsense/segmentation/skin_detector.hpp"
#include "clothsense/simulation/cloth_world.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/scenes.hpp"
#include "clothsense/unfolding/height_image.hpp"
#include "clothsense/unfolding/unfolding_loop.hpp"

namespace clothsense::simulation {
class WorldCameras;
}

namespace clothsense::demo {

// ---- garments -------------------------------------------------------------------------------------

/// The categories of the demo, which both classifiers know: the washcloth (cloth) and the garments of [Diss §3.5]'s
/// hanging set that are large enough at the pile's resolution (socks and underwear are left out: at 3 cm particle
/// spacing a sock is a handful of particles).
const std::vector<core::Category>& demo_categories();
/// The lying categories (core::lying_category) of demo_categories, in order, without repeats.
std::vector<std::string> demo_lying_categories();

/// A garment of the demo: `category` from `seed` at the demo's resolution and size scale. A cloth is a washcloth
/// of real size, the first of the seeded sequence whose sides both lie in 25–35 cm (as the unfolding experiment's).
simulation::Garment make_demo_garment(core::Category category, std::uint64_t seed, const DemoOptions& options);

/// True when a garment is a cloth-type item the unfolding planner is made for (washcloth, towel: category cloth).
bool is_cloth_type(core::Category category);

// ---- views shared by training and queries ----------------------------------------------------------

/// One grasp at the hanging station [Diss §3.3.1]: held at a seeded particle, seen by the side camera, turned 90°
/// about the vertical and seen again. Returns the two colour images with their backgrounds.
struct HangingGrasp {
  cv::Mat front, side, front_background, side_background;
  cv::Mat front_silhouette;  ///< the true silhouette of the front view (figures only)
};
HangingGrasp hang_and_look(const simulation::Garment& garment, std::uint64_t seed, const DemoOptions& options);
/// For figures: `color` cropped to where it differs from `background` (the item), with a margin, at least 4:3.
cv::Mat crop_to_item(const cv::Mat& color, const cv::Mat& background);

/// One instance on the table [Diss §3.3.2.2]: instance 0 laid flat in the canonical pose, the others dropped
/// crumpled from a seeded grasp point; seen by the overhead RGB-D camera.
struct LyingInstanceView {
  features::InstanceFeatures features;
  features::LyingShape shape;                   ///< the outline (for the outline SVM)
  cv::Mat color;                                ///< overhead colour image (figures)
  std::optional<simulation::ClothWorld> world;  ///< the world after the scene (kept on request)
  double coverage_m2 = 0;                       ///< table area the item covers, seen from above [m²]
};
LyingInstanceView lay_and_look(const simulation::Garment& garment, int instance, std::uint64_t seed,
                               const DemoOptions& options, bool keep_world);

/// The overhead Kinect's view of garment 0 on the table as a height image E(x, y) [Diss ch. 4]: heights from the
/// noisy depth (holes inside the cloth filled from their neighbours), the cloth mask from the sensor's
/// segmentation (the world's instance mask). `color` (optional) receives the colour image.
unfolding::HeightImage observe_table(const simulation::ClothWorld& world, const simulation::WorldCameras& cams,
                                     core::Rng& rng, cv::Mat* color);

// ---- stage 1: training ---------------------------------------------------------------------------------

struct TrainedClassifiers {
  std::unique_ptr<classification::HangingClassifier> hanging;
  classification::LcshModel lying;  ///< [Diss]'s settings (libsvm defaults)
  /// Beside it, the lying experiment's variant (*): unit-free gamma = 1/(d var) and class-balanced C for both SVM
  /// kinds (with [Diss]'s gamma = 1/d on features scaled to 0..100 every RBF kernel is ~0 on a small set and each
  /// SVM answers its majority class).
  classification::LcshModel lying_improved;
  /// The lying experiment's best measured method (ours, not in [Diss]): the outline SVM, the category the demo acts on.
  classification::LyingShapeClassifier lying_outline;
  std::vector<std::string> hanging_categories, lying_categories;
  /// Skin colour model for the tracker's segmentation [Diss §5.4.1], trained on the rendered hands holding a
  /// training shirt (the world labels hand pixels); null if that gave no skin pixels.
  std::shared_ptr<const segmentation::SkinDetector> skin;
  std::vector<std::uint64_t> garment_seeds;  ///< of every training article (the skin's shirt included)
  int hanging_views = 0, lying_articles = 0, lying_instances = 0;
  std::uint64_t skin_pixels = 0;
  cv::Mat examples;  ///< one front view per hanging category (figure)
};
/// Generates the training sets from seeds derived from derive_seed(options.seed, 0x7a11) (never the pile's) and
/// trains the hanging classifier (Combo A, [Diss Table 3.3]), the L-C-S-H model with its baseline, and the skin
/// detector.
TrainedClassifiers train_classifiers(const DemoOptions& options, const core::ProgressFn& progress);

// ---- stage 2: the pile and its isolation -----------------------------------------------------------

/// An attempt after which the loop said "extracted" or the world saw a garment come out.
struct IsolationRoundRecord {
  int round = 0;
  int attempts = 0;
  bool extracted = false;   ///< the loop's decision
  std::vector<int> lifted;  ///< garments the world says came out of the pile (ground truth)
  double estimated_height_m = 0;
  cv::Mat overhead, analysis, side;  ///< the left image, top region + grasp point, side view of the lifted item
};
struct IsolationOutcome {
  std::vector<simulation::Garment> garments;  ///< the pile, in drop order
  std::vector<std::uint64_t> garment_seeds;
  std::vector<IsolationRoundRecord> rounds;
  std::vector<int> extraction_order;  ///< garments in the order they came out (one per round that lifted one)
  std::vector<int> left_on_table;
  std::string stop_reason;
  int loop_rounds = 0;  ///< analyses that led to bobbing
  int attempts = 0, multi_picks = 0, false_success = 0, missed = 0;
  cv::Mat pile_overhead;  ///< the pile before the first grasp
  double simulate_s = 0, skill_s = 0;
};
/// Builds the seeded pile and clears it with isolation::clear_pile through SimRobot.
IsolationOutcome isolate_pile(const DemoOptions& options, const core::ProgressFn& progress);

// ---- stage 3/4: classification -----------------------------------------------------------------------

struct HangingOutcome {
  std::string predicted;                      ///< article 1-NN over all views [Diss §3.5.1]
  std::vector<std::string> view_predictions;  ///< 1-NN of each single view
  std::map<std::string, double> category_distances;
  cv::Mat strip;  ///< the views (figure)
};
HangingOutcome classify_hanging(const simulation::Garment& garment, std::uint64_t seed, const DemoOptions& options,
                                const classification::HangingClassifier& classifier);

struct LyingOutcome {
  classification::LcshPrediction prediction;
  std::string predicted, predicted_lch, predicted_baseline;
  std::string improved, improved_lch, improved_baseline;  ///< the same by the (*) model
  std::string outline;                                    ///< the outline SVM's category
  std::vector<cv::Mat> images;                            ///< overhead view of each instance
  double flat_coverage_m2 = 0;                            ///< coverage of the flat instance (NC's cov_flat)
};
LyingOutcome classify_lying(const simulation::Garment& garment, std::uint64_t seed, const DemoOptions& options,
                            const TrainedClassifiers& classifiers);

// ---- stage 5: unfolding ---------------------------------------------------------------------------------

struct UnfoldOutcome {
  unfolding::UnfoldingRun run;
  std::vector<double> pc_flat_curve, nc_curve, coverage_curve;  ///< start + after every pull
  double pc_flat_mu_m = 0;
  cv::Mat before, after, plan;  ///< overhead colour images before and after, first plan overlay
};
/// Flattens `cloth` with both phases of the planner, closed loop through SimRobot. The start is [Diss §4.4.3]'s
/// hardest: slid across the table corner so that it folds on itself (fold_over_edge_scene), then moved to the
/// middle of the table. `flat_coverage_m2` (the item lying flat) normalises the coverage.
UnfoldOutcome unfold_cloth(const simulation::Garment& cloth, double flat_coverage_m2, std::uint64_t seed,
                           const DemoOptions& options, const core::ProgressFn& progress);

// ---- stage 6: tracking ----------------------------------------------------------------------------------

struct TrackingOutcome {
  std::string garment_category;
  int frames = 0, lost_frames = 0, vertices = 0;
  std::vector<std::string> phases;       ///< motion phase of each frame
  std::vector<double> surface_error_mm;  ///< per frame: RMS distance of the tracked vertices to the true surface
  std::vector<double> visible_fraction;  ///< per frame
  /// Diagnosis beside [Diss]'s segmentation: the same tracker fed the world's true garment mask (an upper bound of
  /// what better segmentation would give), and how much of the true garment the skin detector took for skin.
  std::vector<double> surface_error_true_mask_mm;
  std::vector<cv::Mat> overlays_true_mask;  ///< at overlay_frames
  int lost_frames_true_mask = 0;
  double garment_taken_for_skin = 0;  ///< fraction of true garment pixels detected as skin, all frames
  std::vector<cv::Mat> overlays;      ///< a few frames with the tracked mesh drawn
  std::vector<int> overlay_frames;
  bool mesh_created = false;
  double fps = 0;
};
/// A skin detector [Diss §5.4.1] trained on a few frames of two hands holding `shirt` up (a training article):
/// pixels the world labels as hands are skin, every other surface pixel is not; plus `garment_views` (colour images
/// with their true silhouettes) as more non-skin examples, so that garment colours near skin are not taken for it.
/// `pixels` receives the skin samples.
std::shared_ptr<const segmentation::SkinDetector> train_skin_detector(
    const simulation::Garment& shirt, std::uint64_t seed, const DemoOptions& options,
    const std::vector<std::pair<cv::Mat, cv::Mat>>& garment_views, std::uint64_t* pixels);

/// Two hands hold `shirt` by its top corners and move it ([Diss §5.5]); the tracker follows it.
TrackingOutcome track_held_shirt(const simulation::Garment& shirt, std::uint64_t seed, const DemoOptions& options,
                                 std::shared_ptr<const segmentation::SkinDetector> skin,
                                 const core::ProgressFn& progress);

// ---- the whole run ------------------------------------------------------------------------------------------

/// Everything run_demo gathered, for report.json and the page.
struct DemoRun {
  DemoOptions options;
  TrainedClassifiers classifiers;
  IsolationOutcome isolation;
  std::map<int, HangingOutcome> hanging;  ///< by garment index
  std::map<int, LyingOutcome> lying;
  std::map<int, UnfoldOutcome> unfolding;
  std::optional<TrackingOutcome> tracking;
  int shirt = -1;               ///< the garment held up and tracked (-1 = the pile had no shirt)
  bool shirt_isolated = false;  ///< it was one the robot isolated
};

}  // namespace clothsense::demo
