#include "clothsense/isolation/frame_difference.hpp"

#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "clothsense/core/error.hpp"

namespace clothsense::isolation {

std::optional<std::string> FrameDifferenceOptions::validate() const {
  std::ostringstream s;
  if (blur_px < 1 || blur_px % 2 == 0) s << "blur_px must be odd and positive, got " << blur_px;
  else if (pixel_threshold < 0 || pixel_threshold > 255) s << "pixel_threshold must be in 0..255, got " << pixel_threshold;
  else if (!(changed_fraction >= 0 && changed_fraction < 1)) s << "changed_fraction must be in [0, 1), got " << changed_fraction;
  else return std::nullopt;
  return s.str();
}

FrameDifference difference_frames(const cv::Mat& before, const cv::Mat& after, const FrameDifferenceOptions& o) {
  if (auto bad = o.validate()) throw Error("frame difference options", *bad);
  if (before.empty() || after.empty()) throw Error("frame difference", "empty image");
  if (before.size() != after.size() || before.type() != after.type()) {
    std::ostringstream s;
    s << "after image " << after.cols << "x" << after.rows << " does not match before image " << before.cols << "x"
      << before.rows << " (or its type differs)";
    throw Error("frame difference", s.str());
  }
  if (before.depth() != CV_8U) throw Error("frame difference", "images must be 8-bit");
  // Blurred copies: the caller's images (the loop analyses `after` next) stay as the camera gave them.
  cv::Mat a, b;  // new buffers: blurring into a header of `before` would write into the caller's pixels
  if (o.blur_px > 1) {
    cv::blur(before, a, cv::Size(o.blur_px, o.blur_px));
    cv::blur(after, b, cv::Size(o.blur_px, o.blur_px));
  } else {
    a = before;
    b = after;
  }
  FrameDifference out;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  if (diff.channels() > 1) {
    std::vector<cv::Mat> ch;
    cv::split(diff, ch);
    for (std::size_t k = 1; k < ch.size(); ++k) cv::max(ch[0], ch[k], ch[0]);
    diff = ch[0];
  }
  // [Diss §3.2.4]: "simple frame differencing with a threshold": changed(p) = max_c |I_1,c(p) - I_0,c(p)| > tau.
  cv::threshold(diff, out.changed, o.pixel_threshold, 255, cv::THRESH_BINARY);
  out.changed_fraction = static_cast<double>(cv::countNonZero(out.changed)) / static_cast<double>(diff.total());
  out.item_removed = out.changed_fraction > o.changed_fraction;
  return out;
}

}  // namespace clothsense::isolation
