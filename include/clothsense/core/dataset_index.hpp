#pragma once
/// \file dataset_index.hpp
/// `index.json` of a labelled dataset folder (docs/formats.md, "Datasets", version 1): the list of
/// items with their labels and files. Written by the world's dataset generators, read by the skills
/// (which never depend on the simulator) and the experiments.
///
/// ```json
/// {"format_version": 1, "kind": "lying", "seed": 1, "quick": false,
///  "items": [{"id": "a0017_i2", "article": 17, "category": "pants", "characteristics": "0101...",
///             "instance": 2, "attributes": {"pose": "drop", "grasp": "3"},
///             "files": {"color": "a0017_i2/000000.color.png", "depth": "...", "mask": "...",
///                       "camera": "a0017_i2/camera.json"}}]}
/// ```
/// `characteristics` is a 27-character string of 0/1 in [Diss Table 3.2] order (bit i = character i).
/// File paths are relative to the folder in the file and absolute after reading.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "clothsense/core/clothing.hpp"

namespace clothsense::core {

struct DatasetItem {
  std::string id;            ///< unique in the dataset; also a file-name stem
  int article = -1;          ///< physical article this item shows (instances/views share it); -1 = none
  std::string category;      ///< category_name() of the article
  Characteristics characteristics;
  int instance = 0;          ///< instance/view number within the article
  std::map<std::string, std::string> attributes;  ///< free-form labels ("pose": "flat", "view": "side", ...)
  std::map<std::string, std::string> files;       ///< role → path ("color", "depth", "mask", "camera", ...)

  /// The file for `role`; throws clothsense::Error naming the item when it has none.
  const std::string& file(const std::string& role) const;
};

struct DatasetIndex {
  std::string kind;  ///< "pile", "lying", "hanging", "unfold", "track"
  std::uint64_t seed = 0;
  bool quick = false;
  std::vector<DatasetItem> items;
};

/// Reads DIR/index.json; throws clothsense::Error naming the file and item on a missing field, an
/// unknown category, a malformed characteristics string or a listed file that does not exist.
DatasetIndex read_dataset_index(const std::string& dir);
/// Throws clothsense::Error naming `dir` when the index says it is a dataset of another kind than `kind` (a lying
/// dataset handed to the hanging classifier); an index without a kind (written by hand) is accepted.
void check_dataset_kind(const DatasetIndex& index, const std::string& dir, const std::string& kind);
/// Writes DIR/index.json atomically; `files` paths may be absolute or relative to `dir` (written relative).
void write_dataset_index(const std::string& dir, const DatasetIndex& index);

/// "0101..." (27 characters) ↔ bits.
std::string characteristics_to_string(const Characteristics& c);
Characteristics characteristics_from_string(const std::string& s, const std::string& where);

}  // namespace clothsense::core
