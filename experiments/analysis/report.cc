// report.md: the paper's tables side by side with ours.
#include <algorithm>
#include <cmath>
#include <functional>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "experiments/analysis/tables.h"

namespace sightline {
namespace {

using nlohmann::json;

std::string fmt(double x) { return fixed_digits(x); }

std::string pm(const json& row) {
  if (row.at("ci95_low").is_null()) return fmt(row.at("mean").get<double>());
  const double half = (row.at("ci95_high").get<double>() - row.at("ci95_low").get<double>()) / 2;
  return fmt(row.at("mean").get<double>()) + " ± " + fmt(half);
}

std::string paper(const json& row) {
  return row.at("paper").is_null() ? "–" : fmt(row.at("paper").get<double>());
}

struct RowPair {
  const json* ablated = nullptr;
  const json* treated = nullptr;
};

// Pairs each table's rows (same scenario, uav, metric) into (ablated, treated), in table order;
// `treated` holds the treated variant's row.
std::vector<RowPair> pair_rows(const json& table, const std::string& treated, const std::string& ablated) {
  std::vector<RowPair> out;
  std::map<std::string, std::size_t> index;
  for (const auto& row : table) {
    if (row.at("variant") != treated && row.at("variant") != ablated) continue;
    const std::string key = row.at("scenario").get<std::string>() + "|" + row.at("uav").dump() +
                            "|" + row.at("metric").get<std::string>();
    if (!index.count(key)) {
      index[key] = out.size();
      out.emplace_back();
    }
    RowPair& p = out[index[key]];
    (row.at("variant") == treated ? p.treated : p.ablated) = &row;
  }
  return out;
}

int sign(double x, double tol = 1e-9) { return x > tol ? 1 : (x < -tol ? -1 : 0); }

struct Tally {
  int rows = 0, treated_lower = 0, agree = 0, paper_rows = 0, significant = 0;
};

std::string verdict(const RowPair& p, const std::vector<RunRecord>& records, const std::string& treated,
                    const std::string& ablated, Tally& tally) {
  const std::string scenario = p.treated->at("scenario");
  const std::string uav = p.treated->at("uav").is_null() ? "" : p.treated->at("uav").get<std::string>();
  const std::string metric = p.treated->at("metric");
  const Summary e = paired_effect(records, scenario, uav, metric, treated, ablated).summary;
  ++tally.rows;
  const int ours = sign(e.mean);
  if (ours < 0) ++tally.treated_lower;
  const bool sig = e.n >= 2 && (e.ci95_high < 0 || e.ci95_low > 0);
  if (sig) ++tally.significant;
  std::string effect = (e.mean >= 0 ? "+" : "") + fmt(e.mean);
  if (e.n >= 2) effect += " [" + fmt(e.ci95_low) + ", " + fmt(e.ci95_high) + "]";
  std::string agrees = "–";
  if (!p.treated->at("paper").is_null() && !p.ablated->at("paper").is_null()) {
    ++tally.paper_rows;
    const int theirs = sign(p.treated->at("paper").get<double>() - p.ablated->at("paper").get<double>());
    const bool same = ours == theirs;
    if (same) ++tally.agree;
    agrees = same ? (sig || theirs == 0 ? "yes" : "yes (n.s.)") : (sig ? "**no**" : "no (n.s.)");
  }
  return effect + " | " + agrees;
}

// A table of treated against ablated per row. `against_paper`: with the paper's two columns and
// whether the direction agrees; off for two variants of ours that the paper has one column for
// (its effect there is 0 by construction, so a verdict would mean nothing).
void render_table(std::ostringstream& md, const json& table, const std::vector<RunRecord>& records,
                  const std::string& treated, const std::string& ablated, bool with_uav,
                  const std::function<bool(const json& row)>& rows, Tally& tally, bool against_paper) {
  md << "| scenario |" << (with_uav ? " UAV | metric |" : "") << " " << ablated << " (ours) | " << treated
     << " (ours) |";
  if (against_paper) md << " paper " << ablated << " | paper " << treated << " |";
  md << " effect " << treated << " − " << ablated << " [95% CI] |" << (against_paper ? " direction agrees |" : "")
     << "\n";
  md << "|---|" << (with_uav ? "---|---|" : "") << (against_paper ? "---|---|---|---|---|---|\n" : "---|---|---|\n");
  for (const RowPair& p : pair_rows(table, treated, ablated)) {
    if (!p.treated || !p.ablated) continue;
    if (!rows(*p.treated)) continue;
    md << "| " << p.treated->at("scenario").get<std::string>() << " |";
    if (with_uav)
      md << " " << (p.treated->at("uav").is_null() ? "all" : p.treated->at("uav").get<std::string>())
         << " | " << p.treated->at("metric").get<std::string>() << " |";
    const std::string v = verdict(p, records, treated, ablated, tally);
    md << " " << pm(*p.ablated) << " | " << pm(*p.treated) << " | ";
    if (against_paper) {
      md << paper(*p.ablated) << " | " << paper(*p.treated) << " | " << v << " |\n";
    } else {
      md << v.substr(0, v.find(" | ")) << " |\n";
    }
  }
}

// A row of the comparison's metrics and UAVs.
bool in_comparison(const Comparison& c, const json& row) {
  if (std::find(c.metrics.begin(), c.metrics.end(), row.at("metric").get<std::string>()) == c.metrics.end()) return false;
  const std::string uav = row.at("uav").is_null() ? "all" : row.at("uav").get<std::string>();
  for (const std::string& t : c.uavs)
    if (t == uav || (t == "aux" && uav.rfind("aux", 0) == 0)) return true;
  return false;
}

// Whether the paper's values tell the two variants apart in some row: a comparison of two of
// our variants that share the paper's column has an effect of 0 there by construction.
bool against_paper(const json& table, const std::string& treated, const std::string& ablated) {
  for (const RowPair& p : pair_rows(table, treated, ablated))
    if (p.treated && p.ablated && !p.treated->at("paper").is_null() && !p.ablated->at("paper").is_null() &&
        p.treated->at("paper") != p.ablated->at("paper"))
      return true;
  return false;
}

// The label of a comparison in its summary: the table's title up to its colon, and the metrics.
std::string label(const StudyTable& table, const Comparison& c) {
  std::string metrics;
  for (const auto& m : c.metrics) metrics += (metrics.empty() ? "" : ", ") + m;
  return table.title.substr(0, table.title.find(':')) + " (" + metrics + ")";
}

// One table of the study: each of its comparisons with its prose, table and summary lines.
void render_study_table(std::ostringstream& md, const StudyTable& st, const json& table,
                        const std::vector<RunRecord>& records, const Study& study, std::vector<std::string>& disagree) {
  md << "## " << st.title << "\n\n";
  for (const Comparison& c : study.comparisons) {
    if (c.table != st.name) continue;
    if (!c.text.empty()) md << c.text << "\n\n";
    const bool paper = against_paper(table, c.treated, c.ablated);
    const bool with_uav = c.uavs != std::vector<std::string>{"all"};
    Tally t;
    render_table(md, table, records, c.treated, c.ablated, with_uav, [&](const json& row) { return in_comparison(c, row); },
                 t, paper);
    if (paper) {
      md << "\n**Summary:** " << label(st, c) << ": " << c.treated << " is lower in " << t.treated_lower << "/" << t.rows
         << " rows (" << t.significant << " with a 95% CI of the paired effect excluding 0); the "
         << "direction of the effect agrees with the paper in " << t.agree << "/" << t.paper_rows << " rows.\n\n";
    } else {
      md << "\n" << c.treated << " is lower than " << c.ablated << " in " << t.treated_lower << "/" << t.rows << " rows ("
         << t.significant << " with a 95% CI excluding 0).\n\n";
    }
    if (c.metrics.size() > 1) {
      for (const std::string& metric : c.metrics) {
        Tally m;
        for (const RowPair& p : pair_rows(table, c.treated, c.ablated))
          if (p.treated && p.ablated && in_comparison(c, *p.treated) && p.treated->at("metric") == metric)
            (void)verdict(p, records, c.treated, c.ablated, m);
        md << "- " << metric << " rows only: " << c.treated << " is lower in " << m.treated_lower << "/" << m.rows << ".\n";
      }
      md << "\n";
    }
    if (paper && t.agree < t.paper_rows && !c.if_disagrees.empty()) disagree.push_back(c.if_disagrees);
  }
}

}  // namespace

std::string render_report(const Tables& tables, const std::vector<RunRecord>& records, const Study& study) {
  std::ostringstream md;
  int seeds = 0;
  for (const auto& [name, rows] : tables.fixed)
    for (const auto& row : rows) seeds = std::max(seeds, row.at("n").get<int>());
  for (const auto& row : tables.robustness) seeds = std::max(seeds, row.at("n").get<int>());
  std::map<std::string, std::pair<int, int>> collisions;  // variant -> (steps, runs)
  int outside_world = 0;
  for (const auto& r : records) {
    outside_world += static_cast<int>(r.metric("", "steps_outside_world").value_or(0));
    collisions[r.variant].first += static_cast<int>(r.metric("", "collisions").value_or(0));
    ++collisions[r.variant].second;
  }
  md << "# sightline: study `" << study.name << "`\n\n";
  if (!study.description.empty()) md << study.description << "\n\n";
  md << "Ours: mean ± half-width of the 95% Student-t confidence interval over up to "
     << seeds << " seeds per cell. The paper: one run per cell. *Effect* is the paired difference "
        "treated − ablated over the same seeds. The scenarios are reconstructions: the paper gives "
        "no coordinates, so obstacle and waypoint positions are ours (see "
        "`experiments/scenarios/*.json`); compare directions of effects, not absolute values.\n\n"
     << "Collision states (states at which some UAV is in contact, counted once however many are), per variant:";
  for (const StudyVariant& v : study.variants)
    if (collisions.count(v.name))
      md << " " << v.name << " " << collisions[v.name].first << " over " << collisions[v.name].second << " runs;";
  md << " steps with a UAV outside the world box (shrunk by the UAV radius), every variant: " << outside_world
     << " over " << records.size() << " runs.\n\n";
  // Only a merge or resume with --allow-mixed-revisions gets here with more than one.
  std::set<std::string> revisions;
  for (const auto& r : records)
    if (!r.git_revision.empty()) revisions.insert(r.git_revision);
  if (revisions.size() > 1) {
    md << "Runs from " << revisions.size() << " build revisions (accepted with --allow-mixed-revisions):";
    for (const auto& rev : revisions) md << " `" << rev << "`";
    md << ".\n\n";
  }
  std::vector<std::string> disagree;
  for (const auto& [name, rows] : tables.fixed)
    if (!rows.empty()) render_study_table(md, *study.table(name), rows, records, study, disagree);
  if (!disagree.empty()) {
    md << "## Where the results disagree with the paper, and why\n\n";
    for (const auto& d : disagree) md << "- " << d << "\n";
    md << "\n";
  }
  md << render_robustness(tables.robustness, records, study);
  return md.str();
}

}  // namespace sightline
