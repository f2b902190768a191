// The strict configuration reader: types, ranges, unknown keys named, the effective configuration
// and its hash.
#include <gtest/gtest.h>

#include <functional>

#include "cell_model/config_reader.h"

using cell_model::ConfigError;
using cell_model::ConfigReader;
using cell_model::Range;

namespace
{

std::string errorOf(const std::function<void()>& f)
{
  try
  {
    f();
  }
  catch (const ConfigError& e)
  {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ConfigReader, ReadsValuesAndKeepsDefaults)
{
  ConfigReader r(YAML::Load("a: 2\nsub: {x: 0.5, flag: true}\nnames: [l, r]\n"), "/n");
  double a = 1.0, x = 0.0, missing = 7.25;
  bool flag = false;
  std::vector<std::string> names;
  r.get("a", a);
  r.get("sub/x", x, Range::leftOpen(0.0, 1.0));
  r.get("sub/flag", flag);
  r.get("names", names);
  r.get("missing", missing);
  EXPECT_EQ(a, 2.0);  // an integer for a double
  EXPECT_EQ(x, 0.5);
  EXPECT_TRUE(flag);
  EXPECT_EQ(names, (std::vector<std::string>{ "l", "r" }));
  EXPECT_EQ(missing, 7.25);
  EXPECT_NO_THROW(r.finish());
  EXPECT_EQ(r.effectiveText(), "a: 2\nmissing: 7.25\nnames: [l, r]\nsub/flag: true\nsub/x: 0.5\n");
}

TEST(ConfigReader, UnknownKeysAreNamedWithTheNearestKnownOne)
{
  ConfigReader r(YAML::Load("d_min_m: 0.05\nd_mx_m: 0.3\n"), "/fusion");
  double d_min = 0.0, d_max = 0.25;
  r.get("d_min_m", d_min);
  r.get("d_max_m", d_max);
  EXPECT_EQ(errorOf([&] { r.finish(); }), "/fusion: unknown parameter ~d_mx_m (did you mean ~d_max_m?)");
  EXPECT_EQ(d_max, 0.25) << "the misspelt key is not read";
}

TEST(ConfigReader, UnknownKeysInsideMapsAndUnknownMaps)
{
  {
    ConfigReader r(YAML::Load("separation: {human_speed_mps: 1.6, reaction_tme_s: 0.1}\n"), "/f");
    double v = 0, t = 0;
    r.get("separation/human_speed_mps", v);
    r.get("separation/reaction_time_s", t);
    EXPECT_EQ(errorOf([&] { r.finish(); }),
              "/f: unknown parameter ~separation/reaction_tme_s (did you mean ~separation/reaction_time_s?)");
  }
  {
    ConfigReader r(YAML::Load("seperation: {human_speed_mps: 1.6}\n"), "/f");
    double v = 0;
    r.get("separation/human_speed_mps", v);
    EXPECT_EQ(errorOf([&] { r.finish(); }), "/f: unknown parameter ~seperation (did you mean ~separation?)")
        << "a misspelt section is one unknown key";
  }
  {
    ConfigReader r(YAML::Load("zzz: 1\n"), "/f");
    EXPECT_EQ(errorOf([&] { r.finish(); }), "/f: unknown parameter ~zzz") << "no hint when nothing is near";
  }
}

TEST(ConfigReader, AllowedKeysAndSubtreesPass)
{
  ConfigReader r(YAML::Load("diagnostic_period: 1\nother: {a: 1, b: [1, 2]}\n"), "/f");
  r.allow("diagnostic_period");
  r.allow("other");
  EXPECT_NO_THROW(r.finish());
  EXPECT_TRUE(r.effective().empty()) << "allowed keys are someone else's";
}

TEST(ConfigReader, WrongTypesAndRangesNameTheKey)
{
  ConfigReader r(YAML::Load("a: fast\nb: 1.5\nc: [1, 2]\nd: {x: 1}\nn: 2.5\ne: ''\n"), "/n");
  double a = 0, b = 0, c = 0, d = 0;
  int n = 0;
  std::string e = "x";
  EXPECT_EQ(errorOf([&] { r.get("a", a); }), "/n: parameter ~a wrong type (expected a number, is 'fast')");
  EXPECT_EQ(errorOf([&] { r.get("b", b, Range::open(0.0, 1.0)); }), "/n: parameter ~b must be in (0, 1), is 1.5");
  EXPECT_EQ(errorOf([&] { r.get("c", c); }), "/n: parameter ~c wrong type (expected a number)");
  EXPECT_EQ(errorOf([&] { r.get("d", d); }), "/n: parameter ~d wrong type (expected a number)");
  EXPECT_EQ(errorOf([&] { r.get("n", n); }), "/n: parameter ~n wrong type (expected an integer, is '2.5')");
  EXPECT_EQ(errorOf([&] { r.getNonEmpty("e", e); }), "/n: parameter ~e must not be empty");
  EXPECT_EQ(errorOf([&] { r.require("f", a); }), "/n: parameter ~f is required");
  EXPECT_EQ(errorOf([&] { r.check(false, "d_min_m (0.3) must be below d_max_m (0.25)"); }),
            "/n: d_min_m (0.3) must be below d_max_m (0.25)");
}

TEST(ConfigReader, RangeBounds)
{
  EXPECT_TRUE(Range::closed(0, 1).contains(0.0));
  EXPECT_TRUE(Range::closed(0, 1).contains(1.0));
  EXPECT_FALSE(Range::leftOpen(0, 1).contains(0.0));
  EXPECT_TRUE(Range::leftOpen(0, 1).contains(1.0));
  EXPECT_FALSE(Range::rightOpen(0, 1).contains(1.0));
  EXPECT_FALSE(Range::positive().contains(std::nan("")));
  EXPECT_EQ(Range::positive().str(), "(0, inf]");
}

TEST(ConfigReader, TheHashFollowsTheValuesInForceNotTheirSpelling)
{
  auto hashOf = [](const std::string& yaml) {
    ConfigReader r(YAML::Load(yaml), "/n");
    double a = 0.05, b = 2.0;
    r.get("a", a);
    r.get("b", b);
    r.finish();
    return r.hash();
  };
  const std::string base = hashOf("a: 0.05\n");
  EXPECT_EQ(base.size(), 32u);
  EXPECT_EQ(hashOf("a: 0.05\nb: 2\n"), base) << "a default spelt out, an integer for a double";
  EXPECT_EQ(hashOf("b: 2.0\n"), base);
  EXPECT_NE(hashOf("a: 0.06\n"), base);
  EXPECT_NE(hashOf("b: 2.000001\n"), base);
  EXPECT_EQ(ConfigReader::digest("a: 0.05\nb: 2\n"), base) << "the digest of the effective text";
}

TEST(ConfigReader, PartialHashCoversOnlyItsPrefixes)
{
  auto hashOf = [](const std::string& yaml) {
    ConfigReader r(YAML::Load(yaml), "/n");
    double a = 0, b = 0;
    r.get("fusion/a", a);
    r.get("filter/b", b);
    return r.hash({ "fusion/" });
  };
  EXPECT_EQ(hashOf("fusion: {a: 1}\nfilter: {b: 1}\n"), hashOf("fusion: {a: 1}\nfilter: {b: 2}\n"));
  EXPECT_NE(hashOf("fusion: {a: 1}\n"), hashOf("fusion: {a: 2}\n"));
}

TEST(ConfigReader, NothingIsModifiedByReading)
{
  YAML::Node params = YAML::Load("s: {a: 1, b: 2}\n");
  ConfigReader r(params, "/n");
  int a = 0, b = 0;
  r.get("s/a", a);
  r.get("s/b", b);
  EXPECT_EQ(a, 1);
  EXPECT_EQ(b, 2);
  EXPECT_EQ(YAML::Dump(params), "s: {a: 1, b: 2}");
}
