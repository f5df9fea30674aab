#include "clothsense/core/mesh.hpp"

#include "clothsense/core/error.hpp"

namespace clothsense::core {

void Mesh::validate(const std::string& where) const {
  const std::size_t n = vertices.size();
  auto check = [&](std::size_t size, const char* name) {
    if (size != 0 && size != n)
      throw Error(where, std::string(name) + " has " + std::to_string(size) + " entries for " + std::to_string(n) +
                             " vertices");
  };
  check(normals.size(), "normals");
  check(colors.size(), "colors");
  check(uvs.size(), "uvs");
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int i : faces[f])
      if (i < 0 || static_cast<std::size_t>(i) >= n)
        throw Error(where, "face " + std::to_string(f) + " refers to vertex " + std::to_string(i) + " of " +
                               std::to_string(n));
}

}  // namespace clothsense::core
