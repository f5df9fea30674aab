// validate / to_json / flags of every experiment's own options.

#include <algorithm>

#include "clothsense/experiments/hanging.hpp"
#include "clothsense/experiments/isolation.hpp"
#include "clothsense/experiments/lying.hpp"
#include "clothsense/experiments/pose.hpp"
#include "clothsense/experiments/unfolding.hpp"

namespace clothsense::experiments {

namespace {
std::optional<std::string> first_error(std::initializer_list<std::optional<std::string>> errors) {
  for (const auto& e : errors)
    if (e) return e;
  return std::nullopt;
}
}  // namespace

std::optional<std::string> IsolationExperimentOptions::validate() const {
  return check_range("piles", piles, 1, 1000);
}
nlohmann::json IsolationExperimentOptions::to_json() const {
  return {{"piles", optional_json(piles)}};
}
std::string IsolationExperimentOptions::flags() const {
  return flag_text("piles", piles);
}

std::optional<std::string> HangingExperimentOptions::validate() const {
  if (auto e = first_error({check_range("items", items, 0, 1000), check_range("grasps", grasps, 0, 1000),
                            check_range("train-items", train_items, 0, 1000),
                            check_range("train-grasps", train_grasps, 1, 1000)}))
    return e;
  if (items && *items == 1) return std::string("--items must be at least 2 (train and test articles)");
  return std::nullopt;
}
nlohmann::json HangingExperimentOptions::to_json() const {
  return {{"data", data},
          {"items", optional_json(items)},
          {"grasps", optional_json(grasps)},
          {"train_items", optional_json(train_items)},
          {"train_grasps", optional_json(train_grasps)}};
}
std::string HangingExperimentOptions::flags() const {
  return (data.empty() ? std::string() : " --data " + data) + flag_text("items", items) + flag_text("grasps", grasps) +
         flag_text("train-items", train_items) + flag_text("train-grasps", train_grasps);
}

std::optional<std::string> LyingExperimentOptions::validate() const {
  return first_error({check_range("articles", articles, 1, 100000), check_range("instances", instances, 1, 1000),
                      check_range("train-articles", train_articles, 0, 100000),
                      check_range("train-instances", train_instances, 1, 1000)});
}
nlohmann::json LyingExperimentOptions::to_json() const {
  return {{"articles", optional_json(articles)},
          {"instances", optional_json(instances)},
          {"train_articles", optional_json(train_articles)},
          {"train_instances", optional_json(train_instances)}};
}
std::string LyingExperimentOptions::flags() const {
  return flag_text("articles", articles) + flag_text("instances", instances) +
         flag_text("train-articles", train_articles) + flag_text("train-instances", train_instances);
}

std::optional<std::string> UnfoldingExperimentOptions::validate() const {
  if (auto e = first_error({check_range("starts", starts, 1, 1000), check_range("max-pulls", max_pulls, 1, 10000)}))
    return e;
  if (cloths.empty() || cloths == "all") return std::nullopt;
  std::size_t from = 0;
  while (from <= cloths.size()) {
    const std::size_t to = std::min(cloths.find(',', from), cloths.size());
    const std::string name = cloths.substr(from, to - from);
    if (name != "washcloth" && name != "towel" && name != "tshirt")
      return "cloths: '" + name + "' is not washcloth, towel, tshirt (a comma list) or all";
    from = to + 1;
  }
  return std::nullopt;
}
nlohmann::json UnfoldingExperimentOptions::to_json() const {
  nlohmann::json j = {{"starts", optional_json(starts)}, {"max_pulls", optional_json(max_pulls)}};
  if (!cloths.empty()) j["cloths"] = cloths;
  return j;
}
std::string UnfoldingExperimentOptions::flags() const {
  return flag_text("starts", starts) + flag_text("max-pulls", max_pulls) +
         (cloths.empty() ? std::string() : " --cloths " + cloths);
}

std::optional<std::string> PoseExperimentOptions::validate() const {
  return check_range("articles", std::optional<int>(articles), 0, 1000);
}
nlohmann::json PoseExperimentOptions::to_json() const {
  return {{"articles", articles}, {"motion", motion}, {"frame_log", frame_log}, {"runs", runs}};
}
std::string PoseExperimentOptions::flags() const {
  return (articles != 0 ? flag_text("articles", articles) : std::string()) +
         (motion.empty() ? std::string() : " --motion " + motion) + (frame_log ? " --frame-log 1" : "") +
         [this] {
           std::string f;
           for (const auto& r : runs) f += " --runs '" + r + "'";
           return f;
         }();
}

}  // namespace clothsense::experiments
