#include "clothsense/core/clothing.hpp"

namespace clothsense::core {

namespace {
const std::array<std::string, kCategoryCount> kCategoryNames = {
    "short_sleeve_shirt", "long_sleeve_shirt", "pants", "shorts", "dress", "socks", "cloth", "jacket", "underwear"};
}  // namespace

const std::string& category_name(Category c) { return kCategoryNames.at(static_cast<std::size_t>(c)); }

std::optional<Category> category_from_name(const std::string& name) {
  for (std::size_t i = 0; i < kCategoryNames.size(); ++i)
    if (kCategoryNames[i] == name) return static_cast<Category>(i);
  return std::nullopt;
}

const std::vector<Category>& all_categories() {
  static const std::vector<Category> all = [] {
    std::vector<Category> v;
    v.reserve(kCategoryCount);
    for (int i = 0; i < kCategoryCount; ++i) v.push_back(static_cast<Category>(i));
    return v;
  }();
  return all;
}

std::optional<std::string> lying_category(Category c) {
  switch (c) {
    case Category::kShortSleeveShirt:
    case Category::kLongSleeveShirt: return std::string("shirt");
    case Category::kPants: return std::string("pants");
    case Category::kShorts: return std::string("shorts");
    case Category::kDress: return std::string("dress");
    case Category::kSocks: return std::string("socks");
    case Category::kCloth: return std::string("cloth");
    case Category::kJacket: return std::string("jacket");
    case Category::kUnderwear: return std::nullopt;
  }
  return std::nullopt;
}

const std::vector<std::string>& lying_categories() {
  static const std::vector<std::string> v = {"shirt", "cloth", "pants", "shorts", "dress", "socks", "jacket"};
  return v;
}

const std::vector<int>& lying_category_article_counts() {
  static const std::vector<int> v = {85, 30, 25, 25, 10, 22, 5};  // [Diss Table 3.1]
  return v;
}

const std::array<std::string, kCharacteristicCount>& characteristic_names() {
  static const std::array<std::string, kCharacteristicCount> names = {
      "collar",        "front_pockets", "back_pockets", "side_pockets",     "elastic_band", "front_zipper",
      "top_buttons",   "belt_loops",    "top_brackets", "graphic_pictures", "graphic_texts", "dark_colored",
      "colored",       "white_colored", "v_neck",       "denim",            "plaid",         "striped",
      "patterns",      "round_neck",    "ankle_hem",    "thigh_hem",        "inseam",        "shin_hem",
      "wrist_hem",     "shoulder_hem",  "bicep_hem"};
  return names;
}

std::optional<int> characteristic_index(const std::string& name) {
  const auto& n = characteristic_names();
  for (int i = 0; i < kCharacteristicCount; ++i)
    if (n[static_cast<std::size_t>(i)] == name) return i;
  return std::nullopt;
}

}  // namespace clothsense::core
