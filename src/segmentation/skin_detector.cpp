#include "clothsense/segmentation/skin_detector.hpp"

#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"

namespace clothsense::segmentation {

namespace {
constexpr const char* kMagic = "clothsense-skin-model";
}

std::optional<std::string> SkinDetectorOptions::validate() const {
  if (bins < 2 || bins > 256) return "bins must be in [2, 256], got " + std::to_string(bins);
  if (!(threshold > 0 && threshold < 1)) return "threshold must be in (0, 1), got " + std::to_string(threshold);
  if (min_luma < 0 || min_luma > 255) return "min_luma must be in [0, 255], got " + std::to_string(min_luma);
  return std::nullopt;
}

SkinDetector::SkinDetector(SkinDetectorOptions options) : options_(options) {
  if (auto err = options_.validate()) throw Error("SkinDetectorOptions", *err);
  const std::size_t n = static_cast<std::size_t>(options_.bins) * static_cast<std::size_t>(options_.bins);
  skin_counts_.assign(n, 0);
  other_counts_.assign(n, 0);
  update_lookup();
}

int SkinDetector::bin_of(int cr, int cb) const {
  const int b = options_.bins;
  return (cr * b / 256) * b + (cb * b / 256);
}

void SkinDetector::update_lookup() {
  lookup_.resize(skin_counts_.size());
  // pi = the skin fraction of all training pixels (0.5 before any training)
  const double total = static_cast<double>(skin_total_) + static_cast<double>(other_total_);
  const double pi = total > 0 ? static_cast<double>(skin_total_) / total : 0.5;
  for (std::size_t i = 0; i < lookup_.size(); ++i) {
    // P(skin | c) = (N_skin + 2 pi) / (N_skin + N_other + 2): a colour never seen in training gets the prior pi,
    // not 1/2 (with 1/2 >= threshold every unseen garment colour was skin, issue 9).
    const double s = static_cast<double>(skin_counts_[i]);
    const double o = static_cast<double>(other_counts_[i]);
    lookup_[i] = static_cast<float>((s + 2.0 * pi) / (s + o + 2.0));
  }
}

void SkinDetector::add_training_image(const cv::Mat& bgr, const cv::Mat& skin_mask, const cv::Mat& labelled) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw Error("SkinDetector::add_training_image", "image must be CV_8UC3");
  if (skin_mask.size() != bgr.size() || skin_mask.type() != CV_8U)
    throw Error("SkinDetector::add_training_image", "skin mask must be CV_8U of the image's size");
  if (!labelled.empty() && (labelled.size() != bgr.size() || labelled.type() != CV_8U))
    throw Error("SkinDetector::add_training_image", "labelled mask must be CV_8U of the image's size");
  cv::Mat ycrcb;
  cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  for (int y = 0; y < ycrcb.rows; ++y) {
    const cv::Vec3b* row = ycrcb.ptr<cv::Vec3b>(y);
    const uchar* s = skin_mask.ptr<uchar>(y);
    const uchar* l = labelled.empty() ? nullptr : labelled.ptr<uchar>(y);
    for (int x = 0; x < ycrcb.cols; ++x) {
      if (l && !l[x]) continue;
      if (row[x][0] < options_.min_luma) continue;  // never classified as skin: do not train on it
      const int b = bin_of(row[x][1], row[x][2]);
      if (s[x]) {
        ++skin_counts_[static_cast<std::size_t>(b)];
        ++skin_total_;
      } else {
        ++other_counts_[static_cast<std::size_t>(b)];
        ++other_total_;
      }
    }
  }
  update_lookup();
}

double SkinDetector::skin_probability(const cv::Vec3b& bgr) const {
  cv::Mat one(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2]));
  return probability(one).at<float>(0, 0);
}

cv::Mat SkinDetector::probability(const cv::Mat& bgr) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw Error("SkinDetector::probability", "image must be CV_8UC3");
  cv::Mat ycrcb;
  cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  cv::Mat p(bgr.size(), CV_32F);
  for (int y = 0; y < ycrcb.rows; ++y) {
    const cv::Vec3b* row = ycrcb.ptr<cv::Vec3b>(y);
    float* out = p.ptr<float>(y);
    for (int x = 0; x < ycrcb.cols; ++x)
      out[x] = row[x][0] < options_.min_luma ? 0.f
                                             : lookup_[static_cast<std::size_t>(bin_of(row[x][1], row[x][2]))];
  }
  return p;
}

cv::Mat SkinDetector::detect(const cv::Mat& bgr) const {
  if (!trained()) throw Error("SkinDetector::detect", "the detector has not been trained");
  const cv::Mat p = probability(bgr);
  cv::Mat mask = p >= static_cast<float>(options_.threshold);
  return mask;
}

void SkinDetector::save(const std::string& path) const {
  std::ostringstream out;
  out << kMagic << ' ' << kFormatVersion << '\n'
      << "space YCrCb-CrCb\n"
      << "bins " << options_.bins << '\n'
      << "threshold " << options_.threshold << '\n'
      << "min_luma " << options_.min_luma << '\n';
  out << "skin";
  for (auto c : skin_counts_) out << ' ' << c;
  out << "\nother";
  for (auto c : other_counts_) out << ' ' << c;
  out << '\n';
  core::write_text_file(path, out.str());
}

SkinDetector SkinDetector::load(const std::string& path) {
  std::istringstream in(core::read_text_file(path));
  auto fail = [&](const std::string& what) { return Error(path, what); };
  std::string word, space;
  int version = 0;
  if (!(in >> word >> version) || word != kMagic) throw fail("not a clothsense skin model (missing header)");
  if (version != kFormatVersion)
    throw fail("skin model format version " + std::to_string(version) + " is not supported (expected " +
               std::to_string(kFormatVersion) + ")");
  SkinDetectorOptions o;
  if (!(in >> word >> space) || word != "space" || space != "YCrCb-CrCb") throw fail("bad or missing 'space'");
  if (!(in >> word >> o.bins) || word != "bins") throw fail("bad or missing 'bins'");
  if (!(in >> word >> o.threshold) || word != "threshold") throw fail("bad or missing 'threshold'");
  if (!(in >> word >> o.min_luma) || word != "min_luma") throw fail("bad or missing 'min_luma'");
  if (auto err = o.validate()) throw fail(*err);
  SkinDetector d(o);
  for (auto* counts : {&d.skin_counts_, &d.other_counts_}) {
    const char* name = counts == &d.skin_counts_ ? "skin" : "other";
    if (!(in >> word) || word != name) throw fail(std::string("missing '") + name + "' histogram");
    for (auto& c : *counts)
      if (!(in >> c)) throw fail(std::string("'") + name + "' histogram is shorter than bins^2");
  }
  for (auto c : d.skin_counts_) d.skin_total_ += c;
  for (auto c : d.other_counts_) d.other_total_ += c;
  d.update_lookup();
  return d;
}

SkinDetector SkinDetector::builtin() {
  SkinDetector d;
  // Not skin: every chroma (steps of 2) at a mid luma, so no bin is unseen and the box's bins are skin by ratio.
  cv::Mat other(128, 128, CV_8UC3);
  for (int i = 0; i < 128; ++i)
    for (int j = 0; j < 128; ++j) other.at<cv::Vec3b>(i, j) = cv::Vec3b(128, static_cast<uchar>(2 * i), static_cast<uchar>(2 * j));
  cv::cvtColor(other, other, cv::COLOR_YCrCb2BGR);
  d.add_training_image(other, cv::Mat::zeros(other.size(), CV_8U));
  // Skin, the generic prior: the Chai-Ngan box at five lumas (converted to BGR and back, so out-of-gamut colours
  // land where a camera would put them).
  constexpr int kCr0 = 133, kCr1 = 173, kCb0 = 77, kCb1 = 127;
  cv::Mat box(5 * (kCr1 - kCr0 + 1), kCb1 - kCb0 + 1, CV_8UC3);
  for (int l = 0; l < 5; ++l)
    for (int cr = kCr0; cr <= kCr1; ++cr)
      for (int cb = kCb0; cb <= kCb1; ++cb)
        box.at<cv::Vec3b>(l * (kCr1 - kCr0 + 1) + cr - kCr0, cb - kCb0) =
            cv::Vec3b(static_cast<uchar>(60 + 35 * l), static_cast<uchar>(cr), static_cast<uchar>(cb));
  cv::cvtColor(box, box, cv::COLOR_YCrCb2BGR);
  d.add_training_image(box, cv::Mat(box.size(), CV_8U, cv::Scalar(255)));
  // Skin, the world's hands: the renderer's albedo from 40 % to 100 % of its brightness.
  const cv::Vec3b hand(120, 150, 205);  // = simulation::Capsule::color (segmentation does not depend on simulation)
  cv::Mat hands(1, 61, CV_8UC3);
  for (int k = 0; k <= 60; ++k)
    for (int c = 0; c < 3; ++c)
      hands.at<cv::Vec3b>(0, k)[c] = cv::saturate_cast<uchar>(hand[c] * (0.4 + 0.01 * k));
  for (int r = 0; r < 20; ++r) d.add_training_image(hands, cv::Mat(hands.size(), CV_8U, cv::Scalar(255)));
  return d;
}

}  // namespace clothsense::segmentation
