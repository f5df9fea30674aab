#include "clothsense/core/ply.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "support/test_paths.hpp"

namespace clothsense::core {
namespace {

Mesh tetra() {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1.25f}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  m.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {7, 8, 9}};
  m.uvs = {{0, 0}, {1, 0}, {0, 1}, {0.5f, 0.25f}};
  m.normals = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1}};
  return m;
}

void expect_equal(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) {
    EXPECT_EQ(a.vertices[i], b.vertices[i]);
    EXPECT_EQ(a.colors[i], b.colors[i]);
    EXPECT_EQ(a.uvs[i], b.uvs[i]);
    EXPECT_EQ(a.normals[i], b.normals[i]);
  }
  EXPECT_EQ(a.faces, b.faces);
}

TEST(Ply, BinaryAndAsciiRoundTrip) {
  const auto dir = test::fresh_temp_dir("ply");
  for (PlyFormat f : {PlyFormat::kAscii, PlyFormat::kBinaryLittleEndian}) {
    const std::string p = (dir / (f == PlyFormat::kAscii ? "a.ply" : "b.ply")).string();
    write_ply(p, tetra(), f);
    expect_equal(read_ply(p), tetra());
  }
}

TEST(Ply, PointCloudColoursAreWrittenAsRgb) {
  const auto dir = test::fresh_temp_dir("cloud");
  PointCloud c;
  c.points = {{1, 2, 3}};
  c.colors.emplace_back(10, 20, 30);  // BGR
  write_ply((dir / "c.ply").string(), c);
  const Mesh m = read_ply((dir / "c.ply").string());
  ASSERT_EQ(m.colors.size(), 1u);
  EXPECT_EQ(m.colors[0], (std::array<unsigned char, 3>{30, 20, 10}));
}

TEST(Ply, WrongVertexCountIsAnError) {
  const auto dir = test::fresh_temp_dir("bad");
  const std::string fewer = (dir / "fewer.ply").string();
  write_text_file(fewer, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                         "property float z\nend_header\n0 0 0\n1 1 1\n");
  try {
    read_ply(fewer);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("declared in the header"), std::string::npos) << e.what();
  }
  const std::string more = (dir / "more.ply").string();
  write_text_file(more, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                        "property float z\nend_header\n0 0 0\n1 1 1\n");
  EXPECT_THROW(read_ply(more), Error);
  const std::string binary = (dir / "trunc.ply").string();
  write_ply(binary, tetra());
  const std::string text = read_text_file(binary);
  write_text_file(binary, text.substr(0, text.size() - 5));
  EXPECT_THROW(read_ply(binary), Error);
}

TEST(Ply, FaceIndexOutOfRangeIsRejectedBeforeWriting) {
  const auto dir = test::fresh_temp_dir("oob");
  Mesh m = tetra();
  m.faces.push_back({0, 1, 9});
  EXPECT_THROW(write_ply((dir / "x.ply").string(), m), Error);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(Ply, MissingFileAndNotPly) {
  const auto dir = test::fresh_temp_dir("missing");
  EXPECT_THROW(read_ply((dir / "none.ply").string()), Error);
  write_text_file((dir / "x.ply").string(), "hello\n");
  EXPECT_THROW(read_ply((dir / "x.ply").string()), Error);
}

}  // namespace
}  // namespace clothsense::core
