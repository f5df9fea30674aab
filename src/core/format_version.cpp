#include "clothsense/core/format_version.hpp"

#include "clothsense/core/error.hpp"

namespace clothsense::core {

void check_format_version(const nlohmann::json& j, const char* key, int supported, const std::string& path,
                          const std::string& what) {
  if (!j.is_object() || !j.contains(key)) return;
  const nlohmann::json& v = j.at(key);
  if (v.is_number_integer() && v.get<long long>() == supported) return;
  throw Error(path, what + " " + key + " " + v.dump() + " is not supported (this build reads " + std::to_string(supported) + ")");
}

}  // namespace clothsense::core
