#include "clothsense/core/dataset_index.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/format_version.hpp"
#include "clothsense/core/json_number.hpp"
#include "clothsense/version.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace clothsense::core {

const std::string& DatasetItem::file(const std::string& role) const {
  const auto it = files.find(role);
  if (it == files.end()) throw Error("dataset item " + id, "has no \"" + role + "\" file");
  return it->second;
}

std::string characteristics_to_string(const Characteristics& c) {
  std::string s(kCharacteristicCount, '0');
  for (int i = 0; i < kCharacteristicCount; ++i)
    if (c.test(static_cast<std::size_t>(i))) s[static_cast<std::size_t>(i)] = '1';
  return s;
}

Characteristics characteristics_from_string(const std::string& s, const std::string& where) {
  if (s.size() != kCharacteristicCount)
    throw Error(where, "characteristics must be " + std::to_string(kCharacteristicCount) + " characters of 0/1, got " +
                           std::to_string(s.size()));
  Characteristics c;
  for (int i = 0; i < kCharacteristicCount; ++i) {
    const char ch = s[static_cast<std::size_t>(i)];
    if (ch != '0' && ch != '1') throw Error(where, "characteristics may hold only 0 and 1");
    c.set(static_cast<std::size_t>(i), ch == '1');
  }
  return c;
}

DatasetIndex read_dataset_index(const std::string& dir) {
  const std::string path = (fs::path(dir) / "index.json").string();
  json j;
  try {
    j = json::parse(read_text_file(path));
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number beyond a double
    throw Error(path, std::string("not valid JSON: ") + e.what());
  }
  auto need = [&](const json& o, const char* key, const std::string& where) -> const json& {
    if (!o.is_object() || !o.contains(key)) throw Error(path, where + ": missing field \"" + key + "\"");
    return o[key];
  };
  check_format_version(j, "format_version", kFormatVersion, path, "dataset index");
  DatasetIndex index;
  try {
    index.kind = need(j, "kind", "index").get<std::string>();
    index.seed = j.contains("seed") ? json_integer<std::uint64_t>(j["seed"], path, "seed") : 0;
    index.quick = j.value("quick", false);
    const json& items = need(j, "items", "index");
    if (!items.is_array()) throw Error(path, "\"items\" must be an array");
    for (std::size_t n = 0; n < items.size(); ++n) {
      const json& it = items[n];
      DatasetItem item;
      const std::string where = "item " + std::to_string(n);
      item.id = need(it, "id", where).get<std::string>();
      const std::string w = "item " + item.id;
      item.article = it.contains("article") ? json_integer<int>(it["article"], path, w + " article") : -1;
      item.category = it.value("category", std::string());
      if (!item.category.empty() && !category_from_name(item.category))
        throw Error(path, w + ": unknown category \"" + item.category + "\"");
      if (it.contains("characteristics"))
        item.characteristics = characteristics_from_string(it["characteristics"].get<std::string>(), path + ": " + w);
      item.instance = it.contains("instance") ? json_integer<int>(it["instance"], path, w + " instance") : 0;
      if (it.contains("attributes"))
        for (const auto& [k, v] : it["attributes"].items()) item.attributes[k] = v.get<std::string>();
      if (it.contains("files"))
        for (const auto& [role, rel] : it["files"].items()) {
          // Absolute, as documented: a caller that writes the index again must not see paths relative
          // to its working directory (they would be taken as relative to `dir`).
          const fs::path p = (fs::absolute(dir) / rel.get<std::string>()).lexically_normal();
          if (!fs::exists(p)) throw Error(path, w + ": file " + p.string() + " does not exist");
          item.files[role] = p.string();
        }
      index.items.push_back(std::move(item));
    }
  } catch (const json::exception& e) {
    throw Error(path, std::string("malformed: ") + e.what());
  }
  return index;
}

void write_dataset_index(const std::string& dir, const DatasetIndex& index) {
  json items = json::array();
  const fs::path root = fs::absolute(dir);
  for (const DatasetItem& item : index.items) {
    json files = json::object();
    for (const auto& [role, p] : item.files) {
      const fs::path abs = fs::path(p).is_absolute() ? fs::path(p) : root / p;
      files[role] = fs::relative(abs, root).generic_string();
    }
    json it = {{"id", item.id},
               {"article", item.article},
               {"category", item.category},
               {"characteristics", characteristics_to_string(item.characteristics)},
               {"instance", item.instance},
               {"attributes", item.attributes},
               {"files", files}};
    items.push_back(it);
  }
  const json j = {{"format_version", kFormatVersion},
                  {"kind", index.kind},
                  {"seed", index.seed},
                  {"quick", index.quick},
                  {"items", items}};
  ensure_directory(dir);
  write_text_file((root / "index.json").string(), j.dump(1) + "\n");
}

void check_dataset_kind(const DatasetIndex& index, const std::string& dir, const std::string& kind) {
  if (!index.kind.empty() && index.kind != kind)
    throw Error(dir, "is a " + index.kind + " dataset, not a " + kind + " dataset");
}

}  // namespace clothsense::core
