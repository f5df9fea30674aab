#pragma once
/// \file skin_detector.hpp
/// A trainable skin-colour classifier for the graph-cut segmentation of [Diss §5.4.1], which drops the
/// human hands and arms that hold the garment. [Diss] trained its detector [Diss ref. 16] on 1000
/// hand-labelled images; ours is a histogram model in the CrCb chroma plane of YCrCb trained from labelled
/// pixels (our rendered hands give the labels):
///
///   P(skin | c) = (N_skin(c) + 2 pi) / (N_skin(c) + N_other(c) + 2)     (bin frequencies smoothed toward pi)
///
/// where c is the (Cr, Cb) bin of a pixel and pi the skin fraction of all training pixels, so that a colour never
/// seen in training gets the prior pi (with Laplace's 1/2 every unseen garment colour was skin). A pixel is skin when P(skin | c) >= threshold and its luma
/// Y >= min_luma (chroma is meaningless in near-black pixels). Saved as a text model file with a format
/// version (`clothsense-skin-model 1`).

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace clothsense::segmentation {

struct SkinDetectorOptions {
  int bins = 32;             ///< histogram bins per chroma axis (Cr and Cb, 8-bit each)
  double threshold = 0.5;    ///< P(skin | colour) at or above which a pixel is skin
  int min_luma = 20;         ///< pixels darker than this luma Y (0..255) are never skin
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

class SkinDetector {
 public:
  static constexpr int kFormatVersion = 1;

  explicit SkinDetector(SkinDetectorOptions options = {});

  /// Adds the pixels of one labelled image: `skin_mask` (CV_8U, same size) non-zero = skin, zero = not
  /// skin; `labelled` (CV_8U, optional) restricts training to its non-zero pixels. Throws on bad sizes/types.
  void add_training_image(const cv::Mat& bgr, const cv::Mat& skin_mask, const cv::Mat& labelled = {});
  /// True once at least one skin and one non-skin pixel were added (or loaded).
  bool trained() const { return skin_total_ > 0 && other_total_ > 0; }
  std::uint64_t skin_samples() const { return skin_total_; }
  std::uint64_t other_samples() const { return other_total_; }

  /// P(skin | colour) of one BGR colour.
  double skin_probability(const cv::Vec3b& bgr) const;
  /// CV_32F image of P(skin | colour) per pixel (0 where luma < min_luma).
  cv::Mat probability(const cv::Mat& bgr) const;
  /// CV_8U mask, 255 = skin. Throws if the detector is not trained.
  cv::Mat detect(const cv::Mat& bgr) const;

  /// Writes the model file atomically; reads it back. load() throws naming the file on a wrong
  /// header, version or size.
  void save(const std::string& path) const;
  static SkinDetector load(const std::string& path);

  /// The built-in detector (`clothsense track` uses it unless given --skin-model): trained on a generic prior for real
  /// skin, the chroma box Cr in [133, 173], Cb in [77, 127] of Chai & Ngan (1999, "Face segmentation using skin-colour
  /// map"), at lumas 60-200, and on the world's hands (the renderer's skin albedo, Capsule::color, at 40-100 % of its
  /// brightness: ambient to full diffuse light); every chroma outside them is not skin. Deterministic, no file.
  static SkinDetector builtin();

  const SkinDetectorOptions& options() const { return options_; }

 private:
  int bin_of(int cr, int cb) const;
  void update_lookup();

  SkinDetectorOptions options_;
  std::vector<std::uint64_t> skin_counts_, other_counts_;  // bins x bins, row = Cr bin, column = Cb bin
  std::uint64_t skin_total_ = 0, other_total_ = 0;
  std::vector<float> lookup_;  // P(skin | bin)
};

}  // namespace clothsense::segmentation
