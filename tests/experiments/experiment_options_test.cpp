// The experiments' typed options: the ranges validate() accepts, and what the report records of them.

#include <gtest/gtest.h>

#include "clothsense/experiments/hanging.hpp"
#include "clothsense/experiments/isolation.hpp"
#include "clothsense/experiments/lying.hpp"
#include "clothsense/experiments/pose.hpp"
#include "clothsense/experiments/unfolding.hpp"

namespace clothsense::experiments {
namespace {

TEST(ExperimentOptions, DefaultsAreValidAndRecordNoFlags) {
  EXPECT_FALSE(IsolationExperimentOptions().validate());
  EXPECT_FALSE(HangingExperimentOptions().validate());
  EXPECT_FALSE(LyingExperimentOptions().validate());
  EXPECT_FALSE(UnfoldingExperimentOptions().validate());
  EXPECT_FALSE(PoseExperimentOptions().validate());
  EXPECT_EQ(IsolationExperimentOptions().flags(), "");
  EXPECT_EQ(UnfoldingExperimentOptions().flags(), "");
  EXPECT_EQ(PoseExperimentOptions().flags(), "");
  EXPECT_TRUE(IsolationExperimentOptions().to_json().at("piles").is_null());  // unset = the protocol's 20
}

TEST(ExperimentOptions, UnfoldingClothsAreACommaListOfKnownCloths) {
  UnfoldingExperimentOptions o;
  for (const char* ok : {"all", "towel", "washcloth,towel,tshirt", "tshirt,washcloth"}) {
    o.cloths = ok;
    EXPECT_FALSE(o.validate()) << ok;
  }
  o.cloths = "towel,sock";
  ASSERT_TRUE(o.validate());
  EXPECT_NE(o.validate()->find("'sock'"), std::string::npos) << *o.validate();
  o.cloths = "towel,";  // an empty name
  EXPECT_TRUE(o.validate());
  o.cloths = "towel,tshirt";
  EXPECT_EQ(o.flags(), " --cloths towel,tshirt");
  EXPECT_EQ(o.to_json().at("cloths"), "towel,tshirt");
  EXPECT_FALSE(UnfoldingExperimentOptions().to_json().contains("cloths"));  // the protocol's report is as before
}

TEST(ExperimentOptions, RangesAreTheFlagsOnesAndTheErrorNamesTheFlag) {
  IsolationExperimentOptions iso;
  iso.piles = 0;
  ASSERT_TRUE(iso.validate());
  EXPECT_EQ(*iso.validate(), "--piles must be a whole number in [1, 1000], got 0");
  iso.piles = 1000;
  EXPECT_FALSE(iso.validate());
  EXPECT_EQ(iso.flags(), " --piles 1000");
  EXPECT_EQ(iso.to_json().at("piles"), 1000);

  HangingExperimentOptions h;
  h.items = 1;  // one article per category leaves no test article
  ASSERT_TRUE(h.validate());
  EXPECT_NE(h.validate()->find("--items"), std::string::npos);
  h.items = 0;  // 0 = the default size
  EXPECT_FALSE(h.validate());
  h.grasps = 1001;
  EXPECT_NE(h.validate().value_or("").find("--grasps"), std::string::npos);

  UnfoldingExperimentOptions u;
  u.max_pulls = 0;
  EXPECT_NE(u.validate().value_or("").find("--max-pulls"), std::string::npos);
  u.max_pulls = 10000;
  u.starts = 3;
  EXPECT_FALSE(u.validate());
  EXPECT_EQ(u.flags(), " --starts 3 --max-pulls 10000");

  LyingExperimentOptions l;
  l.instances = -1;
  EXPECT_NE(l.validate().value_or("").find("--instances"), std::string::npos);
  // An explicit 0 ran the full 202 x 5 protocol without a word: unset is the default, 0 is out of range.
  l.instances = 0;
  EXPECT_NE(l.validate().value_or("").find("--instances must be a whole number in [1, 1000], got 0"), std::string::npos);
  l.instances.reset();
  l.articles = 0;
  EXPECT_NE(l.validate().value_or("").find("--articles must be a whole number in [1, 100000], got 0"), std::string::npos);

  PoseExperimentOptions p;
  p.articles = 1001;
  EXPECT_NE(p.validate().value_or("").find("--articles"), std::string::npos);
  p.articles = 4;
  p.motion = "regrasp";
  p.frame_log = true;
  EXPECT_EQ(p.flags(), " --articles 4 --motion regrasp --frame-log 1");
}

}  // namespace
}  // namespace clothsense::experiments
