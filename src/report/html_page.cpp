#include "clothsense/report/html_page.hpp"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::report {

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string png_data_uri(const cv::Mat& bgr) {
  if (bgr.empty()) throw Error("png_data_uri", "empty image");
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", bgr, png)) throw Error("png_data_uri", "cannot encode PNG");
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out = "data:image/png;base64,";
  out.reserve(out.size() + (png.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < png.size(); i += 3) {
    const unsigned v = (png[i] << 16) | (png[i + 1] << 8) | png[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == png.size()) {
    const unsigned v = png[i] << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == png.size()) {
    const unsigned v = (png[i] << 16) | (png[i + 1] << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

HtmlPage::HtmlPage(std::string title) : title_(std::move(title)) {}

void HtmlPage::heading(const std::string& text, int level) {
  const std::string l = std::to_string(std::clamp(level, 1, 4));
  body_ += "<h" + l + ">" + html_escape(text) + "</h" + l + ">\n";
}

void HtmlPage::paragraph(const std::string& text) { body_ += "<p>" + html_escape(text) + "</p>\n"; }

void HtmlPage::table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  body_ += "<table>\n<thead><tr>";
  for (const auto& h : header) body_ += "<th>" + html_escape(h) + "</th>";
  body_ += "</tr></thead>\n<tbody>\n";
  for (const auto& row : rows) {
    body_ += "<tr>";
    for (std::size_t i = 0; i < std::max(header.size(), row.size()); ++i)
      body_ += "<td>" + (i < row.size() ? html_escape(row[i]) : std::string()) + "</td>";
    body_ += "</tr>\n";
  }
  body_ += "</tbody></table>\n";
}

void HtmlPage::image(const cv::Mat& bgr, const std::string& caption, int max_width_px) {
  body_ += "<figure><img alt=\"" + html_escape(caption) + "\" style=\"max-width:" + std::to_string(max_width_px) +
           "px\" src=\"" + png_data_uri(bgr) + "\"><figcaption>" + html_escape(caption) + "</figcaption></figure>\n";
  ++images_;
}

void HtmlPage::image_row(const std::vector<cv::Mat>& images, const std::vector<std::string>& captions, int width_px) {
  if (!captions.empty() && captions.size() != images.size()) throw Error("HtmlPage::image_row", "one caption per image");
  body_ += "<div class=\"row\">\n";
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string cap = captions.empty() ? std::string() : captions[i];
    body_ += "<figure><img alt=\"" + html_escape(cap) + "\" style=\"width:" + std::to_string(width_px) + "px\" src=\"" +
             png_data_uri(images[i]) + "\"><figcaption>" + html_escape(cap) + "</figcaption></figure>\n";
    ++images_;
  }
  body_ += "</div>\n";
}

void HtmlPage::raw(const std::string& html) { body_ += html; }

std::string HtmlPage::str() const {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + html_escape(title_) +
         "</title>\n<style>\n"
         "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\n"
         "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;text-align:left}\n"
         "th{background:#eee}figure{display:inline-block;margin:0.5em;vertical-align:top}\n"
         "figcaption{font-size:0.9em;color:#555;text-align:center}.row{display:flex;flex-wrap:wrap}\n"
         "</style>\n</head>\n<body>\n<h1>" +
         html_escape(title_) + "</h1>\n" + body_ + "</body>\n</html>\n";
}

}  // namespace clothsense::report
