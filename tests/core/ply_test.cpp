#include "clothsense/core/ply.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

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

// Inputs found by fuzz/ply_fuzz.cpp (docs/reliability.md): each is rejected with clothsense::Error or read, never UB.
constexpr const char* kFaceHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";

void expect_error_containing(const std::string& ply, const std::string& fragment) {
  const std::string path = (test::fresh_temp_dir("fuzzed") / "x.ply").string();
  write_text_file(path, ply);
  try {
    read_ply(path);
    ADD_FAILURE() << "no error for: " << ply;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Ply, ListValueOutsideTheIntRangeIsAnError) {
  expect_error_containing(std::string(kFaceHeader) + "3 0 1 1.62e10\n", "not an integer in range");
  expect_error_containing(std::string(kFaceHeader) + "3 0 1 0.5\n", "not an integer in range");
}

TEST(Ply, ListLengthThatIsNotACountIsAnError) {
  expect_error_containing(std::string(kFaceHeader) + "-3 0 1 2\n", "not a count");
  expect_error_containing(std::string(kFaceHeader) + "2.5 0 1 2\n", "not a count");
  expect_error_containing(std::string(kFaceHeader) + "1e12 0 1 2\n", "not a count");
}

TEST(Ply, ListLongerThanTheFileEndsAtTheEndOfTheFile) {
  // Two billion indices declared, three present: an error, not a 8 GB allocation.
  expect_error_containing(std::string(kFaceHeader) + "2000000000 0 1 2\n", "file ends inside face 0");
}

TEST(Ply, ElementWithoutPropertiesIsSkippedWhateverItsCount) {
  const std::string path = (test::fresh_temp_dir("empty_element") / "x.ply").string();
  write_text_file(path,
                  "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                  "property float z\nelement junk 999999999999999\nend_header\n0 0 0\n");
  EXPECT_EQ(read_ply(path).vertices.size(), 1u);  // returns at once: no loop over the declared items
}

TEST(Ply, NanFloatColourReadsAsZero) {
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty float red\nproperty float green\nproperty float blue\nend_header\n";
  const float values[6] = {0.f, 0.f, 1.f, std::numeric_limits<float>::quiet_NaN(), 1.f, 0.5f};
  ply.append(reinterpret_cast<const char*>(values), sizeof values);
  const std::string path = (test::fresh_temp_dir("nan_colour") / "x.ply").string();
  write_text_file(path, ply);
  const Mesh m = read_ply(path);
  ASSERT_EQ(m.colors.size(), 1u);
  EXPECT_EQ(m.colors[0][0], 0);
  EXPECT_EQ(m.colors[0][1], 255);
  EXPECT_EQ(m.colors[0][2], 127);
}

}  // namespace
}  // namespace clothsense::core
