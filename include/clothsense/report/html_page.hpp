#pragma once
/// \file html_page.hpp
/// One self-contained HTML page (images inline as base64 PNG, no external files), for the demo's
/// report: a person opens DIR/index.html in a browser and sees everything.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace clothsense::report {

class HtmlPage {
 public:
  explicit HtmlPage(std::string title);

  void heading(const std::string& text, int level = 2);
  void paragraph(const std::string& text);  ///< text is escaped
  /// A table; cells are escaped. Rows shorter than the header are padded.
  void table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);
  /// An image inline as base64 PNG, with a caption; `max_width_px` limits its displayed width.
  void image(const cv::Mat& bgr, const std::string& caption, int max_width_px = 900);
  /// Several images in one row (a strip of figures).
  void image_row(const std::vector<cv::Mat>& images, const std::vector<std::string>& captions, int width_px = 280);
  /// Raw, trusted HTML (for our own markup only).
  void raw(const std::string& html);

  /// The whole page.
  std::string str() const;
  /// Number of inline images (tests check the page carries them).
  int image_count() const { return images_; }

 private:
  std::string title_;
  std::string body_;
  int images_ = 0;
};

/// Escapes &, <, >, " and '.
std::string html_escape(const std::string& text);
/// PNG-encoded, base64 `data:` URI of an image.
std::string png_data_uri(const cv::Mat& bgr);

}  // namespace clothsense::report
