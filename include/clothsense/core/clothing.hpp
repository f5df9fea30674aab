#pragma once
/// \file clothing.hpp
/// The vocabulary shared by the world and the skills: clothing categories and the 27
/// characteristics of [Diss Table 3.2].

#include <array>
#include <bitset>
#include <optional>
#include <string>
#include <vector>

namespace clothsense::core {

/// Garment categories. [Diss §3.3.2.2] uses the seven lying categories shirt, cloth, pants, shorts,
/// dress, socks, jacket; [Diss §3.5] splits shirts into short- and long-sleeve and adds underwear.
enum class Category {
  kShortSleeveShirt,
  kLongSleeveShirt,
  kPants,
  kShorts,
  kDress,
  kSocks,
  kCloth,  ///< towel, washcloth
  kJacket,
  kUnderwear,
};
inline constexpr int kCategoryCount = 9;

/// Stable lower-case names used in files: "short_sleeve_shirt", "long_sleeve_shirt", "pants",
/// "shorts", "dress", "socks", "cloth", "jacket", "underwear".
const std::string& category_name(Category c);
/// Inverse of category_name; nullopt for an unknown name.
std::optional<Category> category_from_name(const std::string& name);
/// All categories in enum order.
const std::vector<Category>& all_categories();

/// The category of [Diss]'s seven-way lying classification: both shirt kinds map to "shirt";
/// underwear has none (nullopt). Names: shirt, cloth, pants, shorts, dress, socks, jacket.
std::optional<std::string> lying_category(Category c);
/// [Diss Table 3.1]'s seven lying categories in its order, and its article counts
/// (85, 30, 25, 25, 10, 22, 5).
const std::vector<std::string>& lying_categories();
const std::vector<int>& lying_category_article_counts();

/// The 27 characteristics of [Diss Table 3.2], in its order.
enum class Characteristic {
  kCollar, kFrontPockets, kBackPockets, kSidePockets, kElasticBand, kFrontZipper, kTopButtons,
  kBeltLoops, kTopBrackets, kGraphicPictures, kGraphicTexts, kDarkColored, kColored, kWhiteColored,
  kVNeck, kDenim, kPlaid, kStriped, kPatterns, kRoundNeck, kAnkleHem, kThighHem, kInseam, kShinHem,
  kWristHem, kShoulderHem, kBicepHem,
};
inline constexpr int kCharacteristicCount = 27;
using Characteristics = std::bitset<kCharacteristicCount>;  ///< bit i = Characteristic i present

/// Stable names used in files: "collar", "front_pockets", ..., "bicep_hem".
const std::array<std::string, kCharacteristicCount>& characteristic_names();
/// Index of a characteristic name; nullopt for an unknown name.
std::optional<int> characteristic_index(const std::string& name);

inline bool has(const Characteristics& c, Characteristic k) { return c.test(static_cast<std::size_t>(k)); }
inline void set(Characteristics& c, Characteristic k, bool v = true) { c.set(static_cast<std::size_t>(k), v); }

}  // namespace clothsense::core
