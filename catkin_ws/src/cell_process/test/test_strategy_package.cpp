// checkStrategyPackage: the shipped strategy with its shipped modules passes; each way a package
// can be wrong is refused, naming what is wrong.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "cell_process/strategy_package.h"

using namespace cell_process;

namespace
{

const std::string kPackage = CELL_PROCESS_SOURCE_DIR;
const std::string kConfig = kPackage + "/../cell_description/config/process/";

std::string read(const std::string& path)
{
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const Catalogue& catalogue()
{
  static const Catalogue c = Catalogue::load(kConfig + "parameters.yaml");
  return c;
}

const Thresholds& thresholds()
{
  static const Thresholds t = loadThresholds(kConfig + "thresholds.yaml");
  return t;
}

struct Shipped
{
  Strategy strategy = loadStrategy(kPackage + "/strategies/mould_insert_A.yaml", catalogue());
  std::map<std::string, std::string> texts;
  Shipped()
  {
    const auto paths = strategy.modulePaths();
    for (std::size_t i = 0; i < paths.size(); ++i)
      texts[strategy.modules[i]] = read(paths[i]);
  }
};

std::string refusal(const Strategy& s, const std::map<std::string, std::string>& texts, const rapid::ImportLimits& limits = {})
{
  try
  {
    checkStrategyPackage(s, texts, thresholds(), limits);
  }
  catch (const std::exception& e)
  {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(StrategyPackage, TheShippedStrategyWithItsModulesPasses)
{
  Shipped p;
  ASSERT_EQ(p.texts.size(), 4u);
  const StrategyPackage package = checkStrategyPackage(p.strategy, p.texts, thresholds());
  EXPECT_EQ(package.strategy.name, "mould_insert_A_standard");
  ASSERT_EQ(package.modules.size(), 4u);
  for (const char* stem : { "qa_scan", "af_pass", "fp_pass", "home" })
    EXPECT_TRUE(package.modules.count(stem)) << stem;
  EXPECT_EQ(package.modules.at("home").name, "home_pos") << "the file's stem names it, the MODULE inside may differ";
  EXPECT_TRUE(package.modules.at("af_pass").findProcedure("af_pass"));
}

TEST(StrategyPackage, EachWrongPackageIsRefusedNamingWhatIsWrong)
{
  Shipped p;
  const std::string af = "../modules/shipped/af_pass.mod";
  ASSERT_TRUE(p.texts.count(af));
  {
    auto texts = p.texts;
    texts.erase(af);
    EXPECT_EQ(refusal(p.strategy, texts), "strategy 'mould_insert_A_standard': module file '" + af + "' is missing");
  }
  {
    auto texts = p.texts;
    texts["extra.mod"] = "MODULE extra\nENDMODULE\n";
    EXPECT_EQ(refusal(p.strategy, texts), "strategy 'mould_insert_A_standard': module file 'extra.mod' is not among its modules");
  }
  {
    auto texts = p.texts;
    texts[af] = "MODULE af_pass\n  PROC other()\n  ENDPROC\nENDMODULE\n";
    EXPECT_EQ(refusal(p.strategy, texts), "strategy 'mould_insert_A_standard': step af_1: no PROC 'af_pass' in module 'af_pass' (" +
                                               af + "); it has: other");
  }
  {
    auto texts = p.texts;
    texts[af] = "MODULE af_pass\n  PROC af_pass(\nENDMODULE\n";
    const std::string why = refusal(p.strategy, texts);
    EXPECT_EQ(why.rfind(af + ":", 0), 0u) << "a parse error names the file, line and column: " << why;
  }
  {
    rapid::ImportLimits small;
    small.max_bytes = 100;
    const std::string why = refusal(p.strategy, p.texts, small);
    EXPECT_NE(why.find("100"), std::string::npos) << "a module over the limit is refused: " << why;
  }
  {
    Strategy s = p.strategy;
    s.home_procedure = "park";
    EXPECT_EQ(refusal(s, p.texts),
              "strategy 'mould_insert_A_standard': home: no PROC 'park' in module 'home_pos' (../modules/shipped/home.mod); it has: home");
  }
  {
    Strategy s = p.strategy;
    s.part.name = "unknown_part";
    const std::string why = refusal(s, p.texts);
    EXPECT_EQ(why.rfind("strategy 'mould_insert_A_standard': ", 0), 0u) << why;
    EXPECT_NE(why.find("unknown_part"), std::string::npos) << why;
  }
  {
    Strategy s = p.strategy;
    s.modules.push_back("other/AF_PASS.mod");
    auto texts = p.texts;
    texts["other/AF_PASS.mod"] = texts[af];
    EXPECT_EQ(refusal(s, texts), "strategy 'mould_insert_A_standard': two module files named 'AF_PASS'");
  }
}

TEST(StrategyPackage, ModulesBesideTheStrategyKeepItsMeaning)
{
  const std::string path = kPackage + "/strategies/mould_insert_A.yaml";
  const std::string flat = withModulesBeside(read(path), "mould_insert_A.yaml");
  const Strategy original = loadStrategy(path, catalogue());
  const Strategy moved = parseStrategy(flat, "flat", catalogue());
  EXPECT_EQ(moved.modules, (std::vector<std::string>{ "qa_scan.mod", "af_pass.mod", "fp_pass.mod", "home.mod" }));
  EXPECT_EQ(moved.name, original.name);
  EXPECT_EQ(moved.part.name, original.part.name);
  EXPECT_EQ(moved.target_sa_um, original.target_sa_um);
  EXPECT_EQ(moved.home_procedure, original.home_procedure);
  ASSERT_EQ(moved.steps.size(), original.steps.size());
  for (std::size_t i = 0; i < moved.steps.size(); ++i)
  {
    EXPECT_EQ(moved.steps[i].id, original.steps[i].id);
    EXPECT_EQ(moved.steps[i].procedure, original.steps[i].procedure);
    EXPECT_EQ(moved.steps[i].values(), original.steps[i].values()) << moved.steps[i].id;
  }
  EXPECT_THROW(withModulesBeside("modules: [a/x.mod, b/x.mod]\n", "two"), StrategyError);
  EXPECT_NE(withModulesBeside("modules: ['cam\\\\af.mod']\n", "windows").find("af.mod"), std::string::npos);
  EXPECT_EQ(withModulesBeside("modules: ['cam\\\\af.mod']\n", "windows").find("cam"), std::string::npos) << "a Windows folder is cut too";
  EXPECT_THROW(withModulesBeside("[1, 2]\n", "list"), StrategyError);
  EXPECT_THROW(withModulesBeside("a: [\n", "broken"), StrategyError);
}
