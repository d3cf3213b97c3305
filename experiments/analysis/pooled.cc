#include "experiments/analysis/pooled.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/json_reader.h"
#include "experiments/analysis/tables.h"
#include "experiments/records/run_record.h"

namespace sightline {
namespace {

using jsonio::Reader;
using nlohmann::json;

// (scenario, seed) -> the run, in the order instances are summed.
using Instances = std::map<std::pair<std::string, std::uint64_t>, const RunRecord*>;

std::string join(const std::vector<std::string>& xs, const char* sep = ", ") {
  std::string out;
  for (const auto& x : xs) out += (out.empty() ? "" : sep) + x;
  return out;
}

// A factor value as tables and messages show it: a string as it is, null as "—".
std::string shown(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "—";
  if (v.is_number()) return jsonio::show_number(v.get<double>());
  return v.dump();
}

// Text safe in a Markdown table cell.
std::string cell_text(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

// "K = 1024, H = 30" of the given factors' values.
std::string level_text(const json& values, const std::vector<std::string>& factors) {
  std::vector<std::string> parts;
  for (const std::string& f : factors) parts.push_back(f + " = " + shown(values.at(f)));
  return join(parts);
}

bool has_values(const json& level, const json& wanted) {
  for (const auto& [f, v] : wanted.items())
    if (level.at(f) != v) return false;
  return true;
}

// Every variant whose factors are the baseline's, and `level`'s own values of the matched ones.
std::vector<std::string> baseline_candidates(const PooledBlock& b, const Study& study, const json& levels, const json& level) {
  json wanted = b.baseline;
  for (const std::string& f : b.match) wanted[f] = level.at(f);
  std::vector<std::string> out;
  for (const StudyVariant& v : study.variants)
    if (has_values(levels.at(v.name), wanted)) out.push_back(v.name);
  return out;
}

json summary_json(const Summary& s) {
  if (s.n == 0) return nullptr;
  return {{"mean", s.mean},
          {"ci95_low", s.n >= 2 ? json(s.ci95_low) : json(nullptr)},
          {"ci95_high", s.n >= 2 ? json(s.ci95_high) : json(nullptr)},
          {"n", s.n}};
}

json level_rows(const PooledBlock& b, const Study& study, const json& levels,
                const std::map<std::string, Instances>& runs, const std::set<std::string>& scenarios) {
  json rows = json::array();
  for (const std::string& name : block_levels(b, study, levels)) {
    const auto mine = runs.find(name);
    if (mine == runs.end()) continue;
    const std::optional<std::string> base = baseline_of(b, study, levels, name);
    const auto theirs = base ? runs.find(*base) : runs.end();
    json metrics = json::object();
    bool any = false;
    for (const PooledMetric& m : b.metrics) {
      std::vector<double> xs, ds;
      for (const auto& [key, r] : mine->second) {
        if (!scenarios.count(key.first)) continue;
        const std::optional<double> x = pooled_value(*r, m);
        if (!x) continue;
        xs.push_back(*x);
        if (theirs == runs.end()) continue;
        const auto other = theirs->second.find(key);
        if (other == theirs->second.end()) continue;
        if (const std::optional<double> y = pooled_value(*other->second, m)) ds.push_back(*x - *y);
      }
      any = any || !xs.empty();
      metrics[m.key] = {{"mean", summary_json(summarize(xs))},
                        {"minus_baseline", theirs == runs.end() ? json(nullptr) : summary_json(summarize(ds))}};
    }
    if (!any) continue;
    rows.push_back({{"variant", name}, {"factors", levels.at(name)}, {"baseline", base ? json(*base) : json(nullptr)},
                    {"metrics", metrics}});
  }
  return rows;
}

std::string fixed(double x, int digits, bool sign) {
  char buf[64];
  std::snprintf(buf, sizeof buf, sign ? "%+.*f" : "%.*f", digits, x);
  return buf;
}

// mean ± half-width, or a signed difference [95% CI]; one instance has no interval.
std::string shown_summary(const json& s, int digits, bool effect) {
  if (s.is_null()) return "—";
  const double mean = s.at("mean").get<double>();
  if (s.at("ci95_low").is_null()) return fixed(mean, digits, effect);
  const double lo = s.at("ci95_low").get<double>(), hi = s.at("ci95_high").get<double>();
  if (!effect) return fixed(mean, digits, false) + " ± " + fixed(mean - lo, digits, false);
  return fixed(mean, digits, true) + " [" + fixed(lo, digits, true) + ", " + fixed(hi, digits, true) + "]";
}

bool excludes_zero(const json& s) {
  return !s.is_null() && !s.at("ci95_low").is_null() &&
         (s.at("ci95_low").get<double>() > 0 || s.at("ci95_high").get<double>() < 0);
}

// The factors a table shows: the block's `show`, else every factor that varies over its rows.
std::vector<std::string> shown_factors(const json& pooled, const json& rows) {
  if (!pooled.at("show").empty()) return pooled.at("show").get<std::vector<std::string>>();
  std::vector<std::string> out;
  for (const std::string& f : pooled.at("factors").get<std::vector<std::string>>()) {
    std::set<std::string> values;
    for (const json& row : rows) values.insert(row.at("factors").at(f).dump());
    if (values.size() > 1) out.push_back(f);
  }
  return out;
}

void render_table(std::ostringstream& md, const json& pooled, const json& rows) {
  const bool paired = !pooled.at("baseline").is_null();
  const std::vector<std::string> factors = shown_factors(pooled, rows);
  md << "| variant |";
  for (const std::string& f : factors) md << " " << cell_text(f) << " |";
  std::size_t columns = 1 + factors.size();
  for (const json& m : pooled.at("metrics")) {
    md << " " << cell_text(m.at("label").get<std::string>()) << " |";
    ++columns;
    if (paired) md << " − baseline [95% CI] |", ++columns;
  }
  md << "\n|";
  for (std::size_t i = 0; i < columns; ++i) md << "---|";
  md << "\n";
  for (const json& row : rows) {
    md << "| " << row.at("variant").get<std::string>() << " |";
    for (const std::string& f : factors) md << " " << cell_text(shown(row.at("factors").at(f))) << " |";
    for (const json& m : pooled.at("metrics")) {
      const json& cell = row.at("metrics").at(m.at("key").get<std::string>());
      const int d = m.at("digits").get<int>();
      md << " " << shown_summary(cell.at("mean"), d, false) << " |";
      if (paired) md << " " << shown_summary(cell.at("minus_baseline"), d, true) << " |";
    }
    md << "\n";
  }
}

// "6 or 30": the instance counts of the table's cells.
std::string cell_counts(const json& rows) {
  std::set<int> ns;
  for (const json& row : rows)
    for (const auto& [key, cell] : row.at("metrics").items())
      if (!cell.at("mean").is_null()) ns.insert(cell.at("mean").at("n").get<int>());
  std::vector<std::string> parts;
  for (int n : ns) parts.push_back(std::to_string(n));
  return join(parts, " or ");
}

// One sentence per metric: the levels whose difference from their baseline excludes 0.
void render_findings(std::ostringstream& md, const json& pooled, const json& rows) {
  for (const json& m : pooled.at("metrics")) {
    const std::string key = m.at("key").get<std::string>();
    const int d = m.at("digits").get<int>();
    std::vector<std::string> higher, lower;
    int paired = 0;
    for (const json& row : rows) {
      const json& e = row.at("metrics").at(key).at("minus_baseline");
      if (e.is_null()) continue;
      ++paired;
      if (!excludes_zero(e)) continue;
      const std::string said = "*" + row.at("variant").get<std::string>() + "* (" + shown_summary(e, d, true) + ")";
      (e.at("mean").get<double>() > 0 ? higher : lower).push_back(said);
    }
    md << "- **" << m.at("label").get<std::string>() << "**: ";
    if (higher.empty() && lower.empty()) {
      md << "no level of " << paired << " differs from its baseline with a 95% CI excluding 0.\n";
      continue;
    }
    md << higher.size() + lower.size() << " of " << paired << " levels differ from their baseline with a 95% CI excluding 0";
    if (!higher.empty()) md << "; higher: " << join(higher);
    if (!lower.empty()) md << "; lower: " << join(lower);
    md << ".\n";
  }
}

}  // namespace

json factor_levels(const Study& study, const std::function<json(const StudyVariant&)>& config_of) {
  json out = json::object();
  std::map<std::string, bool> resolved;
  for (const StudyVariant& v : study.variants) {
    json values = json::object();
    const json config = config_of(v);
    for (const StudyFactor& f : study.factors) {
      switch (f.source) {
        case StudyFactor::Source::kPointer: {
          const json::json_pointer at(f.pointer);
          const bool found = config.contains(at);
          resolved[f.name] = resolved[f.name] || found;
          values[f.name] = found ? config.at(at) : json(nullptr);
          break;
        }
        case StudyFactor::Source::kBuiltIn:
          values[f.name] = v.built_in;
          break;
        case StudyFactor::Source::kGiven: {
          const json* given = study.given_factors.contains(v.name) && study.given_factors.at(v.name).contains(f.name)
                                  ? &study.given_factors.at(v.name).at(f.name)
                                  : nullptr;
          values[f.name] = given ? *given : f.fallback;
          break;
        }
      }
    }
    out[v.name] = values;
  }
  const Reader r(study.source.empty() ? "study " + study.name : study.source);
  for (const StudyFactor& f : study.factors)
    if (f.source == StudyFactor::Source::kPointer && !resolved[f.name])
      r.fail("/factors/" + jsonio::pointer_token(f.name),
             "resolves in no variant's configuration (the keys: sightline config --keys)", json(f.pointer));
  return out;
}

std::vector<std::string> block_levels(const PooledBlock& block, const Study& study, const json& levels) {
  std::vector<std::string> out;
  for (const StudyVariant& v : study.variants) {
    const json& mine = levels.at(v.name);
    bool in = true;
    if (!block.only.is_null())
      for (const auto& [f, values] : block.only.items())
        in = in && std::find(values.begin(), values.end(), mine.at(f)) != values.end();
    if (in) out.push_back(v.name);
  }
  return out;
}

std::optional<std::string> baseline_of(const PooledBlock& block, const Study& study, const json& levels,
                                       const std::string& variant) {
  if (block.baseline.is_null()) return std::nullopt;
  const std::vector<std::string> found = baseline_candidates(block, study, levels, levels.at(variant));
  if (found.size() != 1 || found.front() == variant) return std::nullopt;
  return found.front();
}

void check_pooled(const Study& study, const json& levels) {
  const Reader r(study.source.empty() ? "study " + study.name : study.source);
  for (const PooledBlock& b : study.pooled) {
    const std::vector<std::string> mine = block_levels(b, study, levels);
    if (mine.empty()) r.fail(b.path + "/only", "selects no variant of the study", b.only);
    if (!b.baseline.is_null()) {
      if (std::none_of(study.variants.begin(), study.variants.end(),
                       [&](const StudyVariant& v) { return has_values(levels.at(v.name), b.baseline); }))
        r.fail(b.path + "/baseline", "no variant of the study has this level", b.baseline);
      for (const std::string& name : mine) {
        const std::vector<std::string> found = baseline_candidates(b, study, levels, levels.at(name));
        if (found.size() > 1)
          r.fail(b.path + "/baseline",
                 concat("the baseline of ", name, " is ambiguous: ", join(found), " all have ",
                        level_text(levels.at(found.front()), [&] {
                          std::vector<std::string> fs;
                          for (const auto& [f, v] : b.baseline.items()) fs.push_back(f);
                          fs.insert(fs.end(), b.match.begin(), b.match.end());
                          return fs;
                        }()),
                        " (match on the factor that tells them apart)"),
                 b.baseline);
      }
    }
    if (b.figure) {
      std::map<std::string, std::string> points;  // (series, x) -> variant
      for (const std::string& name : mine) {
        const json& l = levels.at(name);
        if (b.figure->log_x && !(l.at(b.figure->x).is_number() && l.at(b.figure->x).get<double>() > 0))
          r.fail(b.path + "/figure/log_x", concat("variant ", name, "'s ", b.figure->x, " is not a positive number"), l.at(b.figure->x));
        const std::string point = (b.figure->series.empty() ? json(nullptr) : l.at(b.figure->series)).dump() + " " + l.at(b.figure->x).dump();
        const auto [it, fresh] = points.emplace(point, name);
        if (!fresh)
          r.fail(b.path + "/figure", concat("variants ", it->second, " and ", name, " are the same point (", b.figure->x, " = ",
                                            shown(l.at(b.figure->x)),
                                            b.figure->series.empty() ? "" : ", " + b.figure->series + " = " + shown(l.at(b.figure->series)),
                                            "): add a series factor, or narrow the block with \"only\""));
      }
    }
  }
}

std::optional<double> pooled_value(const RunRecord& record, const PooledMetric& m) {
  if (m.uavs.empty()) return record.metric("", m.metric);
  std::vector<double> xs;
  for (std::size_t i = 0; i < record.uavs.size(); ++i) {
    if ((m.uavs == "aux" && i == 0) || (m.uavs == "main" && i != 0)) continue;
    if (const std::optional<double> x = record.metric(uav_name(static_cast<int>(i)), m.metric)) xs.push_back(*x);
  }
  if (xs.empty()) return std::nullopt;
  if (m.reduce == "min") return *std::min_element(xs.begin(), xs.end());
  if (m.reduce == "max") return *std::max_element(xs.begin(), xs.end());
  double sum = 0;
  for (double x : xs) sum += x;
  return m.reduce == "sum" ? sum : sum / static_cast<double>(xs.size());
}

json build_pooled(const PooledBlock& block, const Study& study, const json& levels, const std::vector<RunRecord>& records) {
  std::map<std::string, Instances> runs;
  std::set<std::string> scenarios;
  const std::vector<std::string> mine = block_levels(block, study, levels);
  for (const RunRecord& r : records) {
    runs[r.variant][{r.scenario, r.seed}] = &r;
    if (std::find(mine.begin(), mine.end(), r.variant) != mine.end()) scenarios.insert(r.scenario);
  }
  json metrics = json::array();
  for (const PooledMetric& m : block.metrics)
    metrics.push_back({{"key", m.key}, {"metric", m.metric}, {"uavs", m.uavs.empty() ? json(nullptr) : json(m.uavs)},
                       {"reduce", m.reduce.empty() ? json(nullptr) : json(m.reduce)}, {"label", m.label}, {"digits", m.digits}});
  json factors = json::array();
  for (const StudyFactor& f : study.factors) factors.push_back(f.name);
  json out = {{"schema", kPooledSchema},
              {"study", study.name},
              {"name", block.name},
              {"title", block.title},
              {"text", block.text},
              {"over", block.over},
              {"factors", factors},
              {"show", block.show},
              {"baseline", block.baseline},
              {"match", block.baseline.is_null() ? json(nullptr) : json(block.match)},
              {"metrics", metrics},
              {"scenarios", std::vector<std::string>(scenarios.begin(), scenarios.end())},
              {"levels", level_rows(block, study, levels, runs, scenarios)}};
  json by_scenario = json::object();
  for (const std::string& s : scenarios) by_scenario[s] = level_rows(block, study, levels, runs, {s});
  out["by_scenario"] = by_scenario;
  if (block.figure)
    out["figure"] = {{"x", block.figure->x}, {"series", block.figure->series.empty() ? json(nullptr) : json(block.figure->series)},
                     {"metrics", block.figure->metrics}, {"log_x", block.figure->log_x}};
  else
    out["figure"] = nullptr;
  return out;
}

std::string render_pooled(const json& pooled, bool by_scenario) {
  std::ostringstream md;
  const std::string name = pooled.at("name").get<std::string>();
  const bool families = pooled.at("over").get<std::string>() == "instances";
  const json& rows = pooled.at("levels");
  md << "## " << pooled.at("title").get<std::string>() << "\n\n";
  if (!pooled.at("text").get<std::string>().empty()) md << pooled.at("text").get<std::string>() << "\n\n";
  if (rows.empty()) {
    md << "No run of the block's variants.\n";
    return md.str();
  }
  render_table(md, pooled, rows);
  md << "\n" << cell_counts(rows) << (families ? " (family, seed)" : " (scenario, seed)") << " instances per cell, over "
     << join(pooled.at("scenarios").get<std::vector<std::string>>()) << ".";
  if (!pooled.at("baseline").is_null()) {
    const std::vector<std::string> match = pooled.at("match").get<std::vector<std::string>>();
    std::vector<std::string> fixed_factors;
    for (const auto& [f, v] : pooled.at("baseline").items()) fixed_factors.push_back(f);
    md << " − baseline: the paired difference against the variant with " << level_text(pooled.at("baseline"), fixed_factors)
       << (match.empty() ? "" : " and the level's own " + join(match)) << " (— for a level that is its own baseline).";
  }
  md << " In the study's folder: its numbers, `pooled_" << name << ".json`";
  if (!pooled.at("figure").is_null()) md << ", and its figure, `fig_" << name << ".png`";
  md << ".\n\n";
  if (!pooled.at("baseline").is_null()) render_findings(md, pooled, rows);
  if (by_scenario)
    for (const auto& [scenario, mine] : pooled.at("by_scenario").items()) {
      md << "\n### " << scenario << "\n\n";
      render_table(md, pooled, mine);
    }
  return md.str();
}

}  // namespace sightline
