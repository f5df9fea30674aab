// The one image reader: the same pixels as cv::imread (the oracle), sizes checked before decoding, corrupt files as
// one clothsense::Error and nothing on stderr (issue 22, items 2 and 3).

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/core/rng.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {
namespace {

cv::Mat random_image(int type, std::uint64_t seed) {
  cv::Mat m(37, 53, type);
  cv::theRNG().state = seed;
  cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(CV_MAT_DEPTH(type) == CV_16U ? 65535 : 255));
  return m;
}

std::string error_of(const std::string& path, int flags) {
  try {
    core::read_image_file(path, flags);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for " << path;
  return "";
}

TEST(ImageFile, PngPixelsEqualOpenCvsForEveryTypeAndFlagSeed3) {
  const auto dir = fresh_temp_dir("image_file_oracle");
  const int flags[] = {cv::IMREAD_UNCHANGED, cv::IMREAD_COLOR, cv::IMREAD_GRAYSCALE, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR};
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3}) {
    const std::string path = (dir / ("t" + std::to_string(type) + ".png")).string();
    ASSERT_TRUE(cv::imwrite(path, random_image(type, 3)));
    for (const int f : flags) {
      if (f == cv::IMREAD_GRAYSCALE && CV_MAT_CN(type) > 1) continue;  // libpng's and OpenCV's grey weights round apart
      const cv::Mat want = cv::imread(path, f), got = core::read_image_file(path, f);
      ASSERT_EQ(got.type(), want.type()) << "type " << type << " flags " << f;
      ASSERT_EQ(got.size(), want.size());
      EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0) << "type " << type << " flags " << f;
    }
  }
}

TEST(ImageFile, CorruptPngIsOneErrorWithTheDecodersReasonAndNothingOnStderr) {
  const auto dir = fresh_temp_dir("image_file_corrupt");
  const std::string good = (dir / "good.png").string(), bad = (dir / "bad.png").string();
  ASSERT_TRUE(cv::imwrite(good, random_image(CV_8UC3, 4)));
  std::string bytes = core::read_text_file(good);
  // 20 and 12 bytes: too short for the size in the header; such a PNG went to cv::imread, whose libpng printed
  // "libpng error: Read Error" (found by fuzz/frame_folder_fuzz.cpp).
  for (const std::size_t cut : {bytes.size() / 2, std::size_t{40}, std::size_t{20}, std::size_t{12}}) {
    core::write_text_file(bad, bytes.substr(0, cut));  // truncated
    testing::internal::CaptureStderr();
    const std::string msg = error_of(bad, cv::IMREAD_UNCHANGED);
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
    EXPECT_NE(msg.find(bad), std::string::npos) << msg;
    EXPECT_NE(msg.find("corrupt or truncated PNG"), std::string::npos) << msg;
  }
  std::string flipped = bytes;
  flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x55);  // a CRC or zlib error
  core::write_text_file(bad, flipped);
  testing::internal::CaptureStderr();
  EXPECT_THROW(core::read_image_file(bad, cv::IMREAD_UNCHANGED), Error);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST(ImageFile, JpegPixelsEqualOpenCvsOnRealAndWrittenFramesSeed5) {
  // Real PrimeSense colour JPEGs (../shared/data) and written grey and colour ones, for every flag.
  std::vector<std::string> paths;
  const auto real = shared_data_dir() / "open3d-rgbd" / "color" / "00000.jpg";
  if (std::filesystem::exists(real)) paths.push_back(real.string());
  const auto dir = fresh_temp_dir("image_file_jpeg");
  for (const int type : {CV_8UC1, CV_8UC3}) {
    const std::string path = (dir / ("t" + std::to_string(type) + ".jpg")).string();
    cv::Mat img = random_image(type, 5);
    cv::GaussianBlur(img, img, cv::Size(5, 5), 2.0);  // something a JPEG encodes like a photograph
    ASSERT_TRUE(cv::imwrite(path, img));
    paths.push_back(path);
  }
  const int flags[] = {cv::IMREAD_UNCHANGED, cv::IMREAD_COLOR, cv::IMREAD_GRAYSCALE, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR};
  for (const auto& path : paths)
    for (const int f : flags) {
      const cv::Mat want = cv::imread(path, f), got = core::read_image_file(path, f);
      ASSERT_EQ(got.type(), want.type()) << path << " flags " << f;
      ASSERT_EQ(got.size(), want.size());
      EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0) << path << " flags " << f;
    }
}

TEST(ImageFile, CorruptOrTruncatedJpegIsOneErrorAndNothingOnStderr) {
  // libjpeg's "Premature end of JPEG file" and "Corrupt JPEG data" went to stderr and the image came back patched
  // with grey.
  const auto dir = fresh_temp_dir("image_file_jpeg_corrupt");
  const std::string good = (dir / "good.jpg").string(), bad = (dir / "bad.jpg").string();
  cv::Mat img = random_image(CV_8UC3, 6);
  cv::resize(img, img, cv::Size(320, 240));
  ASSERT_TRUE(cv::imwrite(good, img));
  const std::string bytes = core::read_text_file(good);
  std::string flipped = bytes;
  for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 64; ++i) flipped[i] = static_cast<char>(flipped[i] ^ 0x55);
  for (const std::string& broken : {bytes.substr(0, bytes.size() / 2), flipped}) {
    core::write_text_file(bad, broken);
    testing::internal::CaptureStderr();
    const std::string msg = error_of(bad, cv::IMREAD_COLOR);
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
    EXPECT_NE(msg.find(bad + ": corrupt or truncated JPEG ("), std::string::npos) << msg;
  }
}

TEST(ImageFile, HugeHeaderIsRefusedBeforeDecoding) {
  const auto dir = fresh_temp_dir("image_file_huge");
  const std::string small = (dir / "small.png").string(), huge = (dir / "huge.png").string();
  ASSERT_TRUE(cv::imwrite(small, random_image(CV_16UC1, 5)));
  std::string bytes = core::read_text_file(small);
  // IHDR width and height (big-endian at bytes 16..23) set to 20000 x 20000: 800 MB if decoded.
  for (int k : {16, 20}) {
    bytes[k] = 0; bytes[k + 1] = 0; bytes[k + 2] = static_cast<char>(20000 >> 8); bytes[k + 3] = static_cast<char>(20000 & 0xFF);
  }
  core::write_text_file(huge, bytes);
  EXPECT_EQ(core::image_file_size(huge), cv::Size(20000, 20000));
  const std::string msg = error_of(huge, cv::IMREAD_UNCHANGED);
  EXPECT_NE(msg.find("20000 x 20000 px exceeds the limit"), std::string::npos) << msg;
}

TEST(ImageFile, FolderMissingFileAndNonImageAreNamed) {
  const auto dir = fresh_temp_dir("image_file_names");
  EXPECT_NE(error_of(dir.string(), cv::IMREAD_UNCHANGED).find("is a folder"), std::string::npos);
  EXPECT_NE(error_of((dir / "none.png").string(), cv::IMREAD_UNCHANGED).find("no such file"), std::string::npos);
  core::write_text_file((dir / "text.png").string(), "not an image at all");
  EXPECT_NE(error_of((dir / "text.png").string(), cv::IMREAD_UNCHANGED).find("cannot decode"), std::string::npos);
}

}  // namespace
}  // namespace clothsense::test
