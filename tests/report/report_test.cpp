#include "clothsense/report/report.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/report/plot.hpp"
#include "support/test_paths.hpp"

namespace clothsense::report {
namespace {

TEST(Report, WritesJsonWithStableKeysMarkdownAndFigures) {
  const auto dir = test::fresh_temp_dir("report");
  RunInfo run;
  run.out_dir = dir.string();
  run.seed = 5;
  run.options = {{"articles", 3}};
  run.flags = " --articles 3";
  Report r("demo_exp", run);
  const auto constructed = std::chrono::steady_clock::now();  // after the report's own clock started
  r.config["n"] = 3;
  r.results["rate"] = 0.5;
  r.add_markdown(markdown_table({"a", "b"}, {{"1", percent(0.6283)}}));
  r.add_figure("bars.png", draw_bar_chart({"t", "y", {"g1", "g2"}, {"s"}, {{1.0, 2.0}}}), "bars");
  r.add_timing("stage", 0.25);
  // timing_s.total is the wall time since construction: wait (on the same clock) until 20 ms have passed.
  constexpr double kWaitS = 0.02;
  while (seconds_since(constructed) < kWaitS) {
  }
  r.write();
  const auto j = nlohmann::json::parse(core::read_text_file((dir / "demo_exp.json").string()));
  for (const char* key : {"experiment", "seed", "quick", "config", "results", "timing_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["seed"], 5);
  EXPECT_EQ(j["timing_s"]["stage"], 0.25);
  EXPECT_GE(j["timing_s"]["total"].get<double>(), kWaitS);
  EXPECT_EQ(j["options"]["articles"], 3);
  const std::string md = core::read_text_file((dir / "demo_exp.md").string());
  EXPECT_NE(md.find("62.8%"), std::string::npos);
  EXPECT_NE(md.find("Seed 5, with --articles 3, "), std::string::npos) << md;
  EXPECT_NE(md.find("![bars](bars.png)"), std::string::npos);
  EXPECT_FALSE(cv::imread((dir / "bars.png").string()).empty());
}

TEST(Report, WritesNothingBeforeWriteSoAFailedRunLeavesNoFigureOrFolder) {
  const auto dir = test::fresh_temp_dir("report") / "out";
  RunInfo run;
  run.out_dir = dir.string();
  const cv::Mat fig = draw_bar_chart({"t", "y", {"g1", "g2"}, {"s"}, {{1.0, 2.0}}});
  {
    Report r("failing", run);
    r.add_figure("bars.png", fig, "bars");
    // the experiment fails here: the report is never written
  }
  EXPECT_FALSE(std::filesystem::exists(dir));
  Report r("ok", run);
  r.add_figure("bars.png", fig, "bars");
  EXPECT_THROW(r.add_figure("empty.png", cv::Mat(), "nothing"), Error);
  r.write();
  const cv::Mat back = cv::imread((dir / "bars.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.size(), fig.size());
  EXPECT_EQ(cv::norm(back, fig, cv::NORM_INF), 0.0);
}

TEST(Report, MarkdownTableRejectsRaggedRows) {
  EXPECT_THROW(markdown_table({"a", "b"}, {{"1"}}), Error);
  EXPECT_EQ(markdown_table({"a", "b"}, {{"1", "2"}}), "| a | b |\n| :--- | ---: |\n| 1 | 2 |\n");
}

TEST(Plot, ChartsHaveContentAndRejectBadShapes) {
  LineChart lc{"curve", "pulls", "PC_flat", {{"ours", {0, 1, 2}, {0.1, 0.5, 0.9}}}, 0, 1};
  const cv::Mat l = draw_line_chart(lc);
  ASSERT_FALSE(l.empty());
  EXPECT_LT(cv::mean(l)[0], 254.0);  // something was drawn on the white canvas
  EXPECT_THROW(draw_bar_chart({"t", "y", {"g"}, {"a", "b"}, {{1.0}}}), Error);
  const cv::Mat cm = draw_confusion_matrix({"a", "b"}, {{1, 0}, {0.25, 0.75}}, "cm");
  EXPECT_FALSE(cm.empty());
  EXPECT_THROW(draw_confusion_matrix({"a", "b"}, {{1, 0}}, "cm"), Error);
  const cv::Mat strip = image_strip(
      {cv::Mat(100, 50, CV_8UC3, cv::Scalar(1, 2, 3)), cv::Mat(10, 10, CV_32F, cv::Scalar(1))}, {"a", "b"}, 80);
  EXPECT_EQ(strip.rows, 80 + 26 + 6);
}

}  // namespace
}  // namespace clothsense::report
