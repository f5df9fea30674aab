#include "clothsense/core/ply.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/version.hpp"

namespace clothsense::core {

// ---------------------------------------------------------------- writing

namespace {

template <typename T>
void put(std::ostream& out, T v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);  // x86-64 and aarch64 are little-endian
}

void write_mesh_stream(std::ostream& out, const Mesh& m, PlyFormat format) {
  const bool n = !m.normals.empty(), c = !m.colors.empty(), t = !m.uvs.empty();
  out << "ply\nformat " << (format == PlyFormat::kAscii ? "ascii" : "binary_little_endian") << " 1.0\n";
  out << "comment clothsense format_version 1\n";
  out << "element vertex " << m.vertices.size() << "\n";
  out << "property float x\nproperty float y\nproperty float z\n";
  if (n) out << "property float nx\nproperty float ny\nproperty float nz\n";
  if (c) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (t) out << "property float texture_u\nproperty float texture_v\n";
  out << "element face " << m.faces.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  if (format == PlyFormat::kAscii) {
    out.precision(9);
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      const auto& v = m.vertices[i];
      out << v.x() << ' ' << v.y() << ' ' << v.z();
      if (n) out << ' ' << m.normals[i].x() << ' ' << m.normals[i].y() << ' ' << m.normals[i].z();
      if (c) out << ' ' << int(m.colors[i][0]) << ' ' << int(m.colors[i][1]) << ' ' << int(m.colors[i][2]);
      if (t) out << ' ' << m.uvs[i].x() << ' ' << m.uvs[i].y();
      out << '\n';
    }
    for (const auto& f : m.faces) out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  } else {
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      for (int k = 0; k < 3; ++k) put<float>(out, m.vertices[i][k]);
      if (n)
        for (int k = 0; k < 3; ++k) put<float>(out, m.normals[i][k]);
      if (c)
        for (int k = 0; k < 3; ++k) put<unsigned char>(out, m.colors[i][k]);
      if (t)
        for (int k = 0; k < 2; ++k) put<float>(out, m.uvs[i][k]);
    }
    for (const auto& f : m.faces) {
      put<unsigned char>(out, 3);
      for (int k = 0; k < 3; ++k) put<std::int32_t>(out, f[k]);
    }
  }
}

}  // namespace

void write_ply(const std::string& path, const Mesh& mesh, PlyFormat format) {
  mesh.validate(path);
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error(path, "cannot open for writing");
    write_mesh_stream(out, mesh, format);
    out.close();
    if (!out) throw Error(path, "write failed");
  });
}

void write_ply(const std::string& path, const PointCloud& cloud, PlyFormat format) {
  Mesh m;
  m.vertices = cloud.points;
  m.colors.reserve(cloud.colors.size());
  for (const auto& bgr : cloud.colors) m.colors.push_back({bgr[2], bgr[1], bgr[0]});
  write_ply(path, m, format);
}

// ---------------------------------------------------------------- reading

namespace {

enum class Type { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

Type parse_type(const std::string& s, const std::string& path) {
  if (s == "char" || s == "int8") return Type::kI8;
  if (s == "uchar" || s == "uint8") return Type::kU8;
  if (s == "short" || s == "int16") return Type::kI16;
  if (s == "ushort" || s == "uint16") return Type::kU16;
  if (s == "int" || s == "int32") return Type::kI32;
  if (s == "uint" || s == "uint32") return Type::kU32;
  if (s == "float" || s == "float32") return Type::kF32;
  if (s == "double" || s == "float64") return Type::kF64;
  throw Error(path, "unknown PLY property type \"" + s + "\"");
}

std::size_t type_size(Type t) {
  switch (t) {
    case Type::kI8: case Type::kU8: return 1;
    case Type::kI16: case Type::kU16: return 2;
    case Type::kI32: case Type::kU32: case Type::kF32: return 4;
    case Type::kF64: return 8;
  }
  return 0;
}

struct Property {
  std::string name;
  Type type = Type::kF32;
  bool is_list = false;
  Type count_type = Type::kU8;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> props;
};

// Reads one value as double from a binary or ASCII stream; false at end of data.
class ValueReader {
 public:
  ValueReader(std::istream& in, bool binary) : in_(in), binary_(binary) {}
  bool read(Type t, double& v) {
    if (!binary_) return static_cast<bool>(in_ >> v);
    unsigned char buf[8];
    const std::size_t n = type_size(t);
    if (!in_.read(reinterpret_cast<char*>(buf), static_cast<std::streamsize>(n))) return false;
    switch (t) {
      case Type::kI8: v = *reinterpret_cast<std::int8_t*>(buf); break;
      case Type::kU8: v = buf[0]; break;
      case Type::kI16: { std::int16_t x; std::memcpy(&x, buf, 2); v = x; break; }
      case Type::kU16: { std::uint16_t x; std::memcpy(&x, buf, 2); v = x; break; }
      case Type::kI32: { std::int32_t x; std::memcpy(&x, buf, 4); v = x; break; }
      case Type::kU32: { std::uint32_t x; std::memcpy(&x, buf, 4); v = x; break; }
      case Type::kF32: { float x; std::memcpy(&x, buf, 4); v = x; break; }
      case Type::kF64: { std::memcpy(&v, buf, 8); break; }
    }
    return true;
  }

 private:
  std::istream& in_;
  bool binary_;
};

struct PlyHeader {
  bool binary = false;
  std::vector<Element> elements;
};

/// The header up to end_header: format and the elements with their properties.
PlyHeader read_header(std::istream& in, const std::string& path) {
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) throw Error(path, "not a PLY file (no \"ply\" magic)");
  PlyHeader h;
  bool format_seen = false;
  for (;;) {
    if (!std::getline(in, line)) throw Error(path, "PLY header has no end_header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string f;
      ls >> f;
      if (f == "ascii") h.binary = false;
      else if (f == "binary_little_endian") h.binary = true;
      else throw Error(path, "unsupported PLY format \"" + f + "\" (ascii and binary_little_endian are read)");
      format_seen = true;
    } else if (word == "element") {
      Element e;
      long long count = -1;
      if (!(ls >> e.name >> count) || count < 0) throw Error(path, "malformed element line: " + line);
      e.count = static_cast<std::size_t>(count);
      h.elements.push_back(e);
    } else if (word == "property") {
      if (h.elements.empty()) throw Error(path, "property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        p.is_list = true;
        p.count_type = parse_type(ct, path);
        p.type = parse_type(it, path);
      } else {
        p.type = parse_type(t, path);
        ls >> p.name;
      }
      h.elements.back().props.push_back(p);
    } else if (word == "comment") {
      std::string tool, key;
      int version = 0;
      if (ls >> tool >> key && tool == "clothsense" && key == "format_version" && (!(ls >> version) || version != kFormatVersion))
        throw Error(path, "clothsense PLY format_version in \"" + line + "\" is not supported (this build reads " +
                              std::to_string(kFormatVersion) + ")");
    } else if (word == "end_header") {
      break;
    }
  }
  if (!format_seen) throw Error(path, "PLY header has no format line");
  return h;
}

/// Which property of an element holds what (-1 = absent).
struct PropertyRoles {
  int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1, r = -1, g = -1, b = -1, u = -1, v = -1, face = -1;
  bool normals() const { return nx >= 0 && ny >= 0 && nz >= 0; }
  bool colors() const { return r >= 0 && g >= 0 && b >= 0; }
  bool uvs() const { return u >= 0 && v >= 0; }
};

PropertyRoles property_roles(const Element& e) {
  PropertyRoles p;
  for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
    const std::string& n = e.props[k].name;
    if (n == "x") p.x = k; else if (n == "y") p.y = k; else if (n == "z") p.z = k;
    else if (n == "nx") p.nx = k; else if (n == "ny") p.ny = k; else if (n == "nz") p.nz = k;
    else if (n == "red" || n == "r") p.r = k; else if (n == "green" || n == "g") p.g = k; else if (n == "blue" || n == "b") p.b = k;
    else if (n == "texture_u" || n == "s" || n == "u") p.u = k; else if (n == "texture_v" || n == "t" || n == "v") p.v = k;
    else if (n == "vertex_indices" || n == "vertex_index") p.face = k;
  }
  return p;
}

/// True when v is an integer that an int holds (the lists of PLY hold counts and vertex indices).
bool is_int_value(double v) {
  return std::isfinite(v) && v == std::floor(v) && v >= std::numeric_limits<int>::min() &&
         v <= std::numeric_limits<int>::max();
}

/// Reads one list property of item i; a face's vertex indices become a triangle fan in mesh.faces.
void read_list(ValueReader& reader, const Element& e, std::size_t i, const Property& p, bool face_list, Mesh& mesh,
               const std::string& path) {
  double cnt;
  if (!reader.read(p.count_type, cnt))
    throw Error(path, "file ends inside " + e.name + " " + std::to_string(i) + " of " + std::to_string(e.count) +
                          " declared in the header");
  const std::string where = e.name + " " + std::to_string(i);
  if (!is_int_value(cnt) || cnt < 0) throw Error(path, where + " has a list length that is not a count");
  const int n = static_cast<int>(cnt);
  // Grown as values arrive: a count larger than the file ends at the end of the file, not in one huge allocation.
  std::vector<int> idx;
  idx.reserve(static_cast<std::size_t>(std::min(n, 64)));
  for (int j = 0; j < n; ++j) {
    double v;
    if (!reader.read(p.type, v)) throw Error(path, "file ends inside " + where);
    if (!is_int_value(v)) throw Error(path, where + " holds a list value that is not an integer in range");
    idx.push_back(static_cast<int>(v));
  }
  if (!face_list) return;
  if (n < 3) throw Error(path, "face " + std::to_string(i) + " has fewer than 3 vertices");
  for (std::size_t j = 1; j + 1 < idx.size(); ++j) mesh.faces.push_back({idx[0], idx[j], idx[j + 1]});
}

/// Appends one vertex (position, and normal, colour and uv where the element has them).
void add_vertex(const Element& e, const PropertyRoles& pr, const std::vector<double>& vals, Mesh& mesh) {
  mesh.vertices.emplace_back(vals[pr.x], vals[pr.y], vals[pr.z]);
  if (pr.normals()) mesh.normals.emplace_back(vals[pr.nx], vals[pr.ny], vals[pr.nz]);
  if (pr.colors()) {
    auto to_u8 = [&](int k) {
      double v = vals[k];
      if (e.props[k].type == Type::kF32 || e.props[k].type == Type::kF64) v *= 255.0;
      if (std::isnan(v)) v = 0;
      return static_cast<unsigned char>(std::clamp(v, 0.0, 255.0));
    };
    mesh.colors.push_back({to_u8(pr.r), to_u8(pr.g), to_u8(pr.b)});
  }
  if (pr.uvs()) mesh.uvs.emplace_back(vals[pr.u], vals[pr.v]);
}

/// Reads every item of one element; vertices and faces go into the mesh, other elements are skipped.
void read_element(ValueReader& reader, const Element& e, Mesh& mesh, const std::string& path) {
  const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
  const PropertyRoles pr = property_roles(e);
  if (is_vertex && (pr.x < 0 || pr.y < 0 || pr.z < 0)) throw Error(path, "vertex element lacks x, y or z");
  if (e.props.empty()) return;  // nothing to read, however many items the header declares
  std::vector<double> vals(e.props.size());
  for (std::size_t i = 0; i < e.count; ++i) {
    for (std::size_t k = 0; k < e.props.size(); ++k) {
      const Property& p = e.props[k];
      if (p.is_list) {
        read_list(reader, e, i, p, static_cast<int>(k) == pr.face && is_face, mesh, path);
      } else if (!reader.read(p.type, vals[k])) {
        throw Error(path, "file ends inside " + e.name + " " + std::to_string(i) + " of " + std::to_string(e.count) +
                              " declared in the header");
      }
    }
    if (is_vertex) {
      add_vertex(e, pr, vals, mesh);
      if (!mesh.vertices.back().allFinite()) throw Error(path, "vertex " + std::to_string(i) + " is not finite (NaN or inf)");
    }
  }
}

}  // namespace

Mesh read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "no such file or cannot open");
  const PlyHeader header = read_header(in, path);
  Mesh mesh;
  ValueReader reader(in, header.binary);
  for (const Element& e : header.elements) read_element(reader, e, mesh, path);
  if (!header.binary) {
    double extra;
    if (in >> extra) throw Error(path, "more data than the header declares (wrong vertex or face count)");
  }
  mesh.validate(path);
  return mesh;
}

}  // namespace clothsense::core
