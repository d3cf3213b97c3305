// The robustness table and report section: a study's comparisons (those with `families` on)
// over the instances of random scenario families, paired by seed (every variant of a seed flies the
// same instance), with the fraction of instances in which the treated variant is lower.
#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "experiments/analysis/tables.h"
#include "experiments/records/run_record.h"

namespace sightline {
namespace {

using nlohmann::json;

constexpr double kTie = 1e-9;  // |difference| at or below this is a tie

json ci(const Summary& s) { return s.n >= 2 ? json::array({s.ci95_low, s.ci95_high}) : json(nullptr); }

Summary variant_summary(const std::vector<RunRecord>& records, const std::string& scenario,
                        const std::string& uav, const std::string& metric, const std::string& v) {
  std::map<std::uint64_t, double> by_seed;
  for (const auto& r : records)
    if (r.scenario == scenario && r.variant == v)
      if (const auto x = r.metric(uav, metric)) by_seed[r.seed] = *x;
  std::vector<double> xs;
  for (const auto& [seed, x] : by_seed) xs.push_back(x);
  return summarize(xs);
}

std::string pm(const json& mean, const json& interval) {
  std::string out = fixed_digits(mean.get<double>());
  if (!interval.is_null())
    out += " ± " + fixed_digits((interval[1].get<double>() - interval[0].get<double>()) / 2);
  return out;
}

std::string effect_text(const Summary& e) {
  std::string out = e.mean >= 0 ? "+" : "";
  out += fixed_digits(e.mean);
  if (e.n >= 2) out += " [" + fixed_digits(e.ci95_low) + ", " + fixed_digits(e.ci95_high) + "]";
  return out;
}

// The fixed scenario a built-in family randomizes: "s1_trees_random" -> "s1_trees".
std::string fixed_counterpart(const std::string& family) {
  const std::string suffix = "_random";
  if (family.size() > suffix.size() && family.compare(family.size() - suffix.size(), suffix.size(), suffix) == 0)
    return family.substr(0, family.size() - suffix.size());
  return "";
}

}  // namespace

json build_robustness_table(const std::vector<RunRecord>& records, const Study& study) {
  std::vector<RunRecord> family_runs;
  std::set<std::string> families;
  for (const auto& r : records)
    if (r.random_family) {
      family_runs.push_back(r);
      families.insert(r.scenario);
    }
  json table = json::array();
  std::map<std::string, std::vector<const RunRecord*>> by_family;
  for (const auto& r : family_runs) by_family[r.scenario].push_back(&r);
  for (const Comparison& c : study.comparisons) {
    if (!c.families) continue;  // a comparison of the fixed scenarios only
    for (const std::string& metric : c.metrics)
      for (const std::string& family : families)
        for (const std::string& uav : uav_rows(by_family[family], c.uavs)) {
        const std::string& treated = c.treated;
        const std::string& ablated = c.ablated;
        const PairedEffect e = paired_effect(family_runs, family, uav, metric, treated, ablated);
        if (e.differences.empty()) continue;
        int lower = 0, ties = 0;
        for (double d : e.differences) {
          if (d < -kTie) ++lower;
          else if (d <= kTie) ++ties;
        }
        const Summary t = variant_summary(family_runs, family, uav, metric, treated);
        const Summary a = variant_summary(family_runs, family, uav, metric, ablated);
        const double n = static_cast<double>(e.differences.size());
        table.push_back({{"table", c.table},
                         {"scenario", family},
                         {"uav", uav.empty() ? json(nullptr) : json(uav)},
                         {"metric", metric},
                         {"treated", treated},
                         {"ablated", ablated},
                         {"n", e.summary.n},
                         {"treated_mean", t.mean},
                         {"treated_ci95", ci(t)},
                         {"ablated_mean", a.mean},
                         {"ablated_ci95", ci(a)},
                         {"effect_mean", e.summary.mean},
                         {"effect_ci95", ci(e.summary)},
                         {"treated_lower_fraction", lower / n},
                         {"tie_fraction", ties / n}});
        }
  }
  return table;
}

std::string render_robustness(const json& robustness, const std::vector<RunRecord>& records, const Study& study) {
  if (robustness.empty()) return "";
  std::ostringstream md;
  md << "## Robustness over random instances\n\n"
     << "Each seed of a random family draws one instance (obstacles or shapes, starts, waypoints, operator "
        "noise; the built-in families are files in `experiments/scenarios/`), and every variant of that seed "
        "flies the same instance, so each effect is a paired comparison on identical environments. "
        "Intervals are 95% Student-t intervals over instances: they include how the effect varies "
        "with the layout, where the fixed scenarios' intervals above cover only the operator's and "
        "the sampler's noise on one layout. *Lower in* is the fraction of instances in which the "
        "treated variant's value is lower (ties: equal to 1e-9, typically both 0% occluded).\n\n";
  std::map<std::string, std::pair<int, int>> redraws;  // family -> (sum, max) over its runs' instances
  std::map<std::string, std::set<std::uint64_t>> seeds;
  for (const auto& r : records)
    if (r.random_family && r.instance_redraws && seeds[r.scenario].insert(r.seed).second) {
      auto& [sum, max] = redraws[r.scenario];
      sum += *r.instance_redraws;
      max = std::max(max, *r.instance_redraws);
    }
  md << "Instances per family (rejected draws before them, mean and max):";
  for (const auto& [family, s] : seeds)
    md << " " << family << " " << s.size() << " (" << fixed_digits(static_cast<double>(redraws[family].first) / s.size(), 1)
       << ", " << redraws[family].second << ");";
  md << "\n\n";
  // Collisions are reported, never averaged away: per family, every variant that had any.
  std::map<std::string, std::map<std::string, std::pair<int, int>>> collided;  // family -> variant -> (steps, runs)
  for (const auto& r : records) {
    const int states = static_cast<int>(r.metric("", "collisions").value_or(0));
    if (r.random_family && states > 0) {
      auto& [steps, runs] = collided[r.scenario][r.variant];
      steps += states;
      ++runs;
    }
  }
  md << "Collision states over instances (states at which some UAV's clearance is negative, once per state, summed over a variant's runs):";
  if (collided.empty()) md << " none.";
  for (const auto& [family, by_variant] : collided) {
    md << " " << family << ":";
    for (const auto& [variant, c] : by_variant) md << " " << variant << " " << c.first << " states in " << c.second << " runs;";
  }
  md << "\n\n";
  // Families of shapes: how often the covering spheres the controllers see judge the view otherwise
  // than the shapes themselves (a family of spheres has none, and no line).
  std::map<std::string, std::map<std::string, std::pair<double, int>>> disagree;  // family -> variant -> (sum, runs)
  std::set<std::string> with_shapes;
  for (const auto& r : records) {
    if (!r.random_family) continue;
    double steps = 0;
    for (std::size_t i = 1; i < r.uavs.size(); ++i) steps += r.metric(uav_name(static_cast<int>(i)), "sphere_set_disagreement_steps").value_or(0);
    auto& [sum, runs] = disagree[r.scenario][r.variant];
    sum += steps;
    ++runs;
    if (steps > 0) with_shapes.insert(r.scenario);
  }
  if (!with_shapes.empty()) {
    md << "Covering spheres against the true shapes (mean aux UAV states per run at which the view meeting a "
          "shape's covering spheres and the view meeting the shape disagree, summed over the aux UAVs):";
    const char* family_sep = " ";
    for (const std::string& family : with_shapes) {
      md << family_sep << family << ":";
      const char* sep = " ";
      for (const auto& [variant, d] : disagree[family]) {
        md << sep << variant << " " << fixed_digits(d.first / d.second, 1);
        sep = ", ";
      }
      family_sep = "; ";
    }
    md << ". The spheres reach up to `sphere_tolerance_m` beyond a shape, so they can meet a view that only "
          "passes close to it.\n\n";
  }

  int with_fixed = 0, wider = 0;
  for (const StudyTable& st : study.tables) {
    const std::string& table = st.name;
    if (std::none_of(robustness.begin(), robustness.end(), [&](const json& row) { return row.at("table") == table; }))
      continue;
    md << "### " << st.title << ", over instances\n\n"
       << "| family | UAV | metric | ablated | treated | ablated (mean ± CI) | treated (mean ± CI) | "
          "effect treated − ablated [95% CI] | lower in | ties | fixed scenario's effect [95% CI] |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    int rows = 0, lower_rows = 0, significant = 0;
    for (const auto& row : robustness) {
      if (row.at("table") != table) continue;
      const std::string family = row.at("scenario"), metric = row.at("metric");
      const std::string uav = row.at("uav").is_null() ? "" : row.at("uav").get<std::string>();
      const std::string treated = row.at("treated"), ablated = row.at("ablated");
      Summary e;
      e.mean = row.at("effect_mean");
      e.n = row.at("n");
      if (!row.at("effect_ci95").is_null()) {
        e.ci95_low = row.at("effect_ci95")[0];
        e.ci95_high = row.at("effect_ci95")[1];
      }
      ++rows;
      if (e.mean < -kTie) ++lower_rows;
      if (e.n >= 2 && (e.ci95_high < 0 || e.ci95_low > 0)) ++significant;
      std::string fixed_text = "–";
      const std::string fixed = fixed_counterpart(family);
      const Summary f = paired_effect(records, fixed, uav, metric, treated, ablated).summary;
      if (!fixed.empty() && f.n >= 2 && e.n >= 2) {
        fixed_text = effect_text(f);
        ++with_fixed;
        if (e.ci95_high - e.ci95_low > f.ci95_high - f.ci95_low) ++wider;
      }
      md << "| " << family << " | " << (uav.empty() ? "all" : uav) << " | " << metric << " | " << ablated << " | "
         << treated << " | " << pm(row.at("ablated_mean"), row.at("ablated_ci95")) << " | "
         << pm(row.at("treated_mean"), row.at("treated_ci95")) << " | " << effect_text(e) << " | "
         << fixed_digits(100 * row.at("treated_lower_fraction").get<double>(), 0) << "% | "
         << fixed_digits(100 * row.at("tie_fraction").get<double>(), 0) << "% | " << fixed_text << " |\n";
    }
    md << "\nThe treated variant is lower on average in " << lower_rows << "/" << rows << " rows (" << significant
       << " with a 95% CI excluding 0).\n\n";
  }
  if (with_fixed > 0)
    md << "Of the " << with_fixed << " rows whose fixed scenario ran too, the interval over instances is wider in "
       << wider << ". A wider interval is what an interval over environments should be: it says how well "
          "the family's mean effect is known given that layouts differ, and the fraction of instances "
          "says how often the effect holds on one layout. A narrow fixed-scenario interval only says the "
          "controller is repeatable on that one layout.\n\n";
  return md.str();
}

}  // namespace sightline
