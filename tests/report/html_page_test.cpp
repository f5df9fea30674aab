#include "clothsense/report/html_page.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

namespace clothsense::report {
namespace {

// Decodes standard base64 (test oracle for the encoder).
std::vector<unsigned char> decode_base64(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : 63;
  };
  std::vector<unsigned char> out;
  for (std::size_t i = 0; i + 3 < s.size(); i += 4) {
    const int a = val(s[i]), b = val(s[i + 1]);
    out.push_back(static_cast<unsigned char>((a << 2) | (b >> 4)));
    if (s[i + 2] == '=') break;
    const int c = val(s[i + 2]);
    out.push_back(static_cast<unsigned char>(((b & 15) << 4) | (c >> 2)));
    if (s[i + 3] == '=') break;
    out.push_back(static_cast<unsigned char>(((c & 3) << 6) | val(s[i + 3])));
  }
  return out;
}

TEST(HtmlPage, InlineImageDecodesBackToThePixels) {
  for (int w : {3, 4, 5, 17}) {  // different PNG lengths exercise every base64 padding
    cv::Mat img(7, w, CV_8UC3);
    cv::randu(img, 0, 255);
    const std::string uri = png_data_uri(img);
    const std::string prefix = "data:image/png;base64,";
    ASSERT_EQ(uri.rfind(prefix, 0), 0u);
    const cv::Mat back = cv::imdecode(decode_base64(uri.substr(prefix.size())), cv::IMREAD_COLOR);
    ASSERT_FALSE(back.empty());
    EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);
  }
}

TEST(HtmlPage, EscapesTextAndCountsImages) {
  HtmlPage page("a <b> & c");
  page.paragraph("<script>x</script>");
  page.table({"h"}, {{"1", "2"}});
  page.image(cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 255)), "red");
  const std::string html = page.str();
  EXPECT_EQ(html.find("<script>"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;"), std::string::npos);
  EXPECT_NE(html.find("<title>a &lt;b&gt; &amp; c</title>"), std::string::npos);
  EXPECT_EQ(page.image_count(), 1);
}

}  // namespace
}  // namespace clothsense::report
