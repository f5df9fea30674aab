// `clothsense demo`'s page checked in a real browser: headless Chromium opens DIR/index.html of a quick run; the
// page's own script counts the images the browser decoded (naturalWidth > 0) into body[data-images-rendered], which
// must equal the number of <img> in the file, every one a data: URI. A screenshot must not be blank.
// Skipped (with a message) when chromium is not installed (scripts/setup.sh installs it).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <string>

#include "clothsense/core/atomic_file.hpp"
#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;

namespace {

std::string find_chromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const std::string cmd = std::string("command -v ") + name + " >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return name;
  }
  return "";
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
  return n;
}

}  // namespace

TEST(DemoPageInBrowser, QuickSeed11RendersEveryInlineImage) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (apt-get install --no-install-recommends chromium)";
  ASSERT_TRUE(fs::exists(CLOTHSENSE_CLI_PATH)) << "build the clothsense target first";
  const fs::path tmp = clothsense::test::fresh_temp_dir("browser");
  const fs::path out = tmp / "out";
  const auto r = clothsense::test::run_cli("demo --quick --quiet --seed 11 --out '" + out.string() + "'", tmp / "run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path page = fs::absolute(out / "index.html");
  const std::string html = clothsense::core::read_text_file(page.string());
  const int images = count(html, "<img");
  ASSERT_GT(images, 5);
  EXPECT_EQ(count(html, "src=\"data:image/png;base64,"), images);

  const std::string flags = " --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir='" +
                            (tmp / "profile").string() + "' ";
  const fs::path dom = tmp / "dom.html";
  const std::string dump = chromium + flags + "--virtual-time-budget=5000 --dump-dom 'file://" + page.string() + "' >'" +
                           dom.string() + "' 2>'" + (tmp / "chromium.err").string() + "'";
  ASSERT_EQ(std::system(dump.c_str()), 0) << clothsense::test::slurp(tmp / "chromium.err");
  const std::string rendered = clothsense::test::slurp(dom);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(rendered, m, std::regex("data-images-rendered=\"([0-9]+)\"")))
      << "the page's load script did not run";
  EXPECT_EQ(std::stoi(m[1].str()), images);

  const fs::path shot = tmp / "shot.png";
  const std::string screenshot = chromium + flags + "--window-size=1200,1600 --screenshot='" + shot.string() + "' 'file://" +
                                 page.string() + "' >/dev/null 2>>'" + (tmp / "chromium.err").string() + "'";
  ASSERT_EQ(std::system(screenshot.c_str()), 0) << clothsense::test::slurp(tmp / "chromium.err");
  const cv::Mat img = cv::imread(shot.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  double lo = 0, hi = 0;
  cv::minMaxLoc(img, &lo, &hi);
  EXPECT_GT(hi - lo, 100.0) << "blank screenshot";
}
