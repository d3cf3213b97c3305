// Cost terms are declared once, in a model's term table (pic/cost_terms.h): the configuration
// keys, the diagnostics' weighted terms and the replay page's term names are derived from it,
// so a term added to a table appears in all of them with nothing else edited.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/config/controller_config.h"
#include "experiments/loop/diagnostics.h"
#include "pic/cost_terms.h"

namespace sightline {
namespace {

// A model of one's own with a term the UAV model lacks.
struct JerkTerms {
  enum Term : int { kGoal, kJerk, kCount };
  static constexpr std::array<pic::CostTermInfo, kCount> kTable = [] {
    std::array<pic::CostTermInfo, kCount> t{};
    t[kGoal] = {"goal", 1.0, "|p - goal|^2 per step"};
    t[kJerk] = {"jerk", 0.5, "|u_t - u_{t-1}|^2 per step"};
    return t;
  }();
  static_assert(pic::every_term_declared(kTable));
};

TEST(CostTermRegistry, ANewTermIsAConfigurationKeyAndADiagnosticsField) {
  const std::vector<ConfigKey> keys = cost_weight_keys("aux_weights", JerkTerms::kTable);
  ASSERT_EQ(keys.size(), 2u);
  EXPECT_EQ(keys[1].path(), "/aux_weights/jerk");
  EXPECT_STREQ(keys[1].what, "|u_t - u_{t-1}|^2 per step");
  EXPECT_EQ(keys[1].range(), ">= 0");
  const std::array<double, JerkTerms::kCount> values = {1.5, 2.5};
  const nlohmann::json line = cost_terms_json(JerkTerms::kTable, values, 0.25);
  EXPECT_EQ(line, (nlohmann::json{{"goal", 1.5}, {"jerk", 2.5}, {kImportanceTerm, 0.25}}));
  EXPECT_EQ(cost_term_names(JerkTerms::kTable), (std::vector<std::string>{"goal", "jerk", kImportanceTerm}));
  // Its weights start at the table's defaults.
  const pic::TermWeights<JerkTerms> w;
  EXPECT_EQ(w[JerkTerms::kJerk], 0.5);
}

TEST(CostTermRegistry, ATableWithAMissingOrRepeatedRowIsRefused) {
  constexpr std::array<pic::CostTermInfo, 2> missing = [] {
    std::array<pic::CostTermInfo, 2> t{};
    t[0] = {"goal", 1.0, "x"};
    return t;
  }();
  static_assert(!pic::every_term_declared(missing));
  constexpr std::array<pic::CostTermInfo, 2> repeated = {{{"goal", 1.0, "x"}, {"goal", 2.0, "y"}}};
  static_assert(!pic::every_term_declared(repeated));
}

// The UAV model's table is what the configuration and the diagnostics name.
TEST(CostTermRegistry, TheUavTableNamesTheWeightKeysAndTheDiagnostics) {
  std::vector<std::string> aux, main;
  for (const ConfigKey& k : controller_config_keys()) {
    if (k.section == "aux_weights") aux.push_back(k.key);
    if (k.section == "main_weights") main.push_back(k.key);
  }
  std::vector<std::string> names;
  for (const pic::CostTermInfo& t : pic::UavCostTerms::kTable) names.push_back(t.name);
  EXPECT_EQ(aux, names);
  EXPECT_EQ(main, names);
  names.push_back(kImportanceTerm);
  EXPECT_EQ(cost_term_names(pic::UavCostTerms::kTable), names);
  // The defaults: the main UAV's are the table's, the aux UAVs' the closed loop's own.
  const RunConfig c;
  for (int t = 0; t < pic::UavCostTerms::kCount; ++t)
    EXPECT_EQ(c.main_weights[t], pic::UavCostTerms::kTable[t].default_weight) << names[t];
}

}  // namespace
}  // namespace sightline
