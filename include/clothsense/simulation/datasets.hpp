#pragma once
/// \file datasets.hpp
/// The labelled datasets every experiment of [Diss] needs, generated in the simulated world and
/// written in our layout (docs/formats.md, "Simulated datasets", version 1): frames through
/// core::write_frame, masks `NNNNNN.mask.png`, true meshes `NNNNNN.vertices.ply`, `labels.json`
/// per item folder, and `index.json` (core/dataset_index.hpp) at the top, which is all the skills read.
///
/// Kinds (issue 4):
/// - `pile`: piles of 5–8 garments on the table; overhead stereo pair + RGB-D, masks, top item.
/// - `lying`: [Diss Table 3.1] articles (85 shirts, 30 cloths, 25 pants, 25 shorts, 10 dresses,
///   22 socks, 5 jackets), 5 instances each (1 flat canonical + 4 crumpled drops from random
///   grasp points, [Diss §3.3.2.2]); overhead RGB-D with mask and labels.
/// - `hanging`: 6 categories × 5 items × 10 grasps × 2 views (front, side after a 90° turn) =
///   600 side-camera images with silhouettes ([Diss §3.5]).
/// - `unfold`: a washcloth started dropped, folded over the table corner, placed ([Diss §4.4.3]);
///   overhead RGB-D and height images.
/// - `track`: two hands hold a shirt / pants / shorts / poster and translate, scale, rotate it in
///   and out of plane, then release and regrasp one corner ([Diss §5.5]); textured and textureless
///   variants; per frame the true mesh.
///
/// Generation is deterministic (item k's seed is core::derive_seed(seed, k) whatever the shard or
/// order), resumable (a work unit whose folder holds a valid unit index.json is skipped) and
/// shardable (`shard_index` of `shard_count` does units k with k % shard_count == shard_index).
/// DIR/index.json is written once every unit of the dataset is present (by whichever shard
/// finishes last); DIR/generator.json records kind, seed, quick and count, and a second run with
/// other settings into the same folder is refused.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/progress.hpp"
#include "clothsense/core/task_pool.hpp"
#include "clothsense/simulation/sensor_rig.hpp"

namespace clothsense::simulation {

struct DatasetOptions {
  std::string out_dir;           ///< dataset folder (created)
  std::uint64_t seed = 1;
  /// Size; 0 = the default: [Diss]'s size, or the quick size with `quick`. Meaning per kind:
  /// pile = piles, lying = articles (split over categories in Table 3.1's proportions),
  /// hanging = items per category, unfold = starts per configuration, track = articles.
  int count = 0;
  bool quick = false;            ///< smallest set that exercises everything, coarse garments, short motions
  int instances = 0;             ///< lying: instances per article (0 = 5 [Diss §3.3.2.2], quick 2); ≥ 1 flat + drops
  int grasps = 0;                ///< hanging: grasps per item (0 = 10 [Diss §3.3.1], quick 2)
  /// lying: the articles split equally over the seven categories (the first count % 7 get one more)
  /// instead of Table 3.1's proportions (5 jackets in 202): a training set for the rare categories.
  bool balanced_categories = false;
  int shard_index = 0;           ///< this run's share, 0 ≤ shard_index < shard_count
  int shard_count = 1;
  double rest_spacing_m = 0.02;        ///< garment particle spacing of full datasets [m]
  double quick_rest_spacing_m = 0.045; ///< coarse garments of quick datasets [m]
  WorldCameraOptions cameras;    ///< sensors
  core::ProgressFn progress;     ///< one call per finished (or skipped) work unit
  core::TaskPool* pool = nullptr;  ///< units in parallel on its threads (same bytes as one thread); null = serial
  std::optional<std::string> validate() const;
};

/// Each returns the index of the dataset: all items when the dataset is complete (and then
/// DIR/index.json is written), else the items present so far (other shards still missing).
/// Throws clothsense::Error on invalid options or a folder generated with other settings.
core::DatasetIndex generate_pile_dataset(const DatasetOptions& options);
core::DatasetIndex generate_lying_dataset(const DatasetOptions& options);
core::DatasetIndex generate_hanging_dataset(const DatasetOptions& options);
core::DatasetIndex generate_unfold_dataset(const DatasetOptions& options);
core::DatasetIndex generate_track_dataset(const DatasetOptions& options);

/// By name: "pile", "lying", "hanging", "unfold", "track".
core::DatasetIndex generate_dataset(const std::string& kind, const DatasetOptions& options);
const std::vector<std::string>& dataset_kinds();

/// Number of work units (simulations) the dataset needs, for planning shards.
int dataset_unit_count(const std::string& kind, const DatasetOptions& options);

/// Scale-out (README, "Scaling out"): the datasets that shards made into folders of their own (same settings,
/// `shard_index` i of `shard_count` n each, e.g. one per Slurm array task or Kubernetes job index) merged into
/// `out_dir`: their unit folders copied in, generator.json and index.json written — the same bytes as one unsharded
/// run. Throws clothsense::Error, before copying anything, when the shards were made with other settings or a unit
/// is in none of them. `out_dir` may be one of the shard folders or hold units of an earlier merge.
core::DatasetIndex merge_dataset_shards(const std::vector<std::string>& shard_dirs, const std::string& out_dir);

/// The version of the layouts written here (docs/formats.md, "Simulated datasets").
inline constexpr int kSimulatedDatasetVersion = 1;

}  // namespace clothsense::simulation
