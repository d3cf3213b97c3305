// report.md: the paper's tables side by side with ours.
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "experiments/tables.h"
#include "experiments/variant.h"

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
  const json* full = nullptr;
};

// Pairs each table's rows (same scenario, uav, metric) into (ablated, treated), in table order;
// `full` holds the treated variant's row.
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
    (row.at("variant") == treated ? p.full : p.ablated) = &row;
  }
  return out;
}

int sign(double x, double tol = 1e-9) { return x > tol ? 1 : (x < -tol ? -1 : 0); }

struct Tally {
  int rows = 0, full_lower = 0, agree = 0, paper_rows = 0, significant = 0;
};

std::string verdict(const RowPair& p, const std::vector<RunRecord>& records, const std::string& treated,
                    const std::string& ablated, Tally& tally) {
  const std::string scenario = p.full->at("scenario");
  const std::string uav = p.full->at("uav").is_null() ? "" : p.full->at("uav").get<std::string>();
  const std::string metric = p.full->at("metric");
  const Summary e = paired_effect(records, scenario, uav, metric, treated, ablated).summary;
  ++tally.rows;
  const int ours = sign(e.mean);
  if (ours < 0) ++tally.full_lower;
  const bool sig = e.n >= 2 && (e.ci95_high < 0 || e.ci95_low > 0);
  if (sig) ++tally.significant;
  std::string effect = (e.mean >= 0 ? "+" : "") + fmt(e.mean);
  if (e.n >= 2) effect += " [" + fmt(e.ci95_low) + ", " + fmt(e.ci95_high) + "]";
  std::string agrees = "–";
  if (!p.full->at("paper").is_null() && !p.ablated->at("paper").is_null()) {
    ++tally.paper_rows;
    const int theirs = sign(p.full->at("paper").get<double>() - p.ablated->at("paper").get<double>());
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
                  const std::string& what, Tally& tally, bool against_paper = true) {
  md << "| scenario |" << (with_uav ? " UAV | metric |" : "") << " " << ablated << " (ours) | " << treated
     << " (ours) |";
  if (against_paper) md << " paper " << ablated << " | paper " << treated << " |";
  md << " effect " << treated << " − " << ablated << " [95% CI] |" << (against_paper ? " direction agrees |" : "")
     << "\n";
  md << "|---|" << (with_uav ? "---|---|" : "") << (against_paper ? "---|---|---|---|---|---|\n" : "---|---|---|\n");
  for (const RowPair& p : pair_rows(table, treated, ablated)) {
    if (!p.full || !p.ablated) continue;
    if (p.full->at("metric") != what && what != "*") continue;
    md << "| " << p.full->at("scenario").get<std::string>() << " |";
    if (with_uav)
      md << " " << (p.full->at("uav").is_null() ? "all" : p.full->at("uav").get<std::string>())
         << " | " << p.full->at("metric").get<std::string>() << " |";
    const std::string v = verdict(p, records, treated, ablated, tally);
    md << " " << pm(*p.ablated) << " | " << pm(*p.full) << " | ";
    if (against_paper) {
      md << paper(*p.ablated) << " | " << paper(*p.full) << " | " << v << " |\n";
    } else {
      md << v.substr(0, v.find(" | ")) << " |\n";
    }
  }
}

void summary_line(std::ostringstream& md, const std::string& what, const Tally& t,
                  const std::string& treated = to_string(Variant::kFull)) {
  md << "\n**Summary:** " << what << ": " << treated << " is lower in " << t.full_lower << "/" << t.rows
     << " rows (" << t.significant << " with a 95% CI of the paired effect excluding 0); the "
     << "direction of the effect agrees with the paper in " << t.agree << "/" << t.paper_rows
     << " rows.\n\n";
}

// Tables II-IV over the fixed scenarios, side by side with the paper's, and why rows differ.
void render_paper_tables(std::ostringstream& md, const Tables& tables, const std::vector<RunRecord>& records) {
  Tally t2, t2p, t2m, t2q, t2qf, t3, t4, t4o;
  md << "## Table II: % of time occluded, Task 3 (LoS avoidance) inactive vs active\n\n"
     << "`full` runs our cone-safe Task 3 (the threshold raised by r (1/cos(θ/2) − 1) so that the "
        "whole cone stays clear, plus a 1.5 m activation buffer); `paper_los` runs the paper's "
        "(the clearance of p2 alone, switching on below γ and driven to γ). Both are compared with "
        "the paper's \"Task 3 active\" column.\n\n";
  render_table(md, tables.los, records, to_string(Variant::kFull), to_string(Variant::kNoLos), false, "*", t2);
  summary_line(md, "Table II (% occluded)", t2);
  render_table(md, tables.los, records, to_string(Variant::kPaperLos), to_string(Variant::kNoLos), false, "*", t2p);
  summary_line(md, "Table II, the paper's Task 3 (% occluded)", t2p, to_string(Variant::kPaperLos));
  md << "**What the wider margin buys:** the paired effect of our margin over the paper's "
        "(full − paper_los) on the same seeds:\n\n";
  render_table(md, tables.los, records, to_string(Variant::kFull), to_string(Variant::kPaperLos), false, "*", t2m,
               false);
  md << "\nfull is lower than paper_los in " << t2m.full_lower << "/" << t2m.rows << " scenarios ("
     << t2m.significant << " with a 95% CI excluding 0). The paper's p2 alone does not keep the cone "
        "clear: a sphere whose clearance of p2 is in [0, r (1/cos(θ/2) − 1)) can still overlap the "
        "cone's slant surface, and a switch at γ leaves no room to brake before it.\n\n";
  // Predictive Task 3: its rows only when the sweep ran it.
  bool predictive = false;
  for (const auto& row : tables.los)
    if (row.at("variant") == to_string(Variant::kPredictiveLos)) predictive = true;
  if (predictive) {
    md << "**What looking ahead buys:** `predictive_los` runs full's Task 3 on the lesser of the current "
          "clearance and the one predicted `thc/los_prediction_s` ahead, every body (the obstacles' "
          "centres, the aux and the main UAV, so the cone too) extrapolated at constant velocity "
          "(sightline's docs/model.md, \"THC\"): a row switches on before a moving obstacle reaches "
          "the zone, not once it is there. Against Task 3 off (the paper's column is its Task 3 active: it "
          "has no predictive variant):\n\n";
    render_table(md, tables.los, records, to_string(Variant::kPredictiveLos), to_string(Variant::kNoLos), false, "*",
                 t2q);
    summary_line(md, "Table II, the predictive Task 3 (% occluded)", t2q, to_string(Variant::kPredictiveLos));
    md << "And its paired effect over full (predictive_los − full) on the same seeds:\n\n";
    render_table(md, tables.los, records, to_string(Variant::kPredictiveLos), to_string(Variant::kFull), false, "*",
                 t2qf, false);
    md << "\npredictive_los is lower than full in " << t2qf.full_lower << "/" << t2qf.rows << " scenarios ("
       << t2qf.significant << " with a 95% CI excluding 0).\n\n";
  }

  md << "## Table III: distance error to the viewpoint distance (m), Task 2 inactive vs active\n\n";
  render_table(md, tables.distance, records, to_string(Variant::kFull), to_string(Variant::kNoDistance), true, "*", t3);
  Tally t3mean;
  for (const RowPair& p : pair_rows(tables.distance, to_string(Variant::kFull), to_string(Variant::kNoDistance)))
    if (p.full && p.ablated && p.full->at("metric") == "distance_error_mean_m") {
      verdict(p, records, to_string(Variant::kFull), to_string(Variant::kNoDistance), t3mean);
    }
  summary_line(md, "Table III (all rows)", t3);
  md << "Mean-error rows only: full is lower in " << t3mean.full_lower << "/" << t3mean.rows
     << ".\n\n";

  md << "## Table IV: path length (m) and % occluded, PID vs PIC for Task 4\n\n";
  render_table(md, tables.pic, records, to_string(Variant::kFull), to_string(Variant::kPid), true, "path_length_m", t4);
  summary_line(md, "Table IV (path length)", t4);
  render_table(md, tables.pic, records, to_string(Variant::kFull), to_string(Variant::kPid), true, "occluded_percent", t4o);
  summary_line(md, "Table IV (% occluded)", t4o);

  // Why rows disagree: the mechanisms behind them, said once per table that has such rows.
  bool full_occluded = false;  // above 1% in some scenario
  for (const auto& row : tables.los)
    if (row.at("variant") == to_string(Variant::kFull) && row.at("mean").get<double>() > 1.0) full_occluded = true;
  const bool any_disagreement = t2.agree < t2.paper_rows || full_occluded || t3.agree < t3.paper_rows ||
                                t4.agree < t4.paper_rows || t4o.agree < t4o.paper_rows;
  if (any_disagreement) md << "## Where the results fall short or disagree with the paper, and why\n\n";
  if (full_occluded)
    md << "- Table II, occlusion left in full: with priority kept under saturation, a fast "
        "obstacle's Task 3 request is scaled as one vector (direction kept) after Task 2 has taken "
        "its share, where a per-axis clamp of the composed command gave Task 3 more acceleration "
        "along the box's diagonals; s2's flying obstacles then cross aux1's cone for a few steps. "
        "A run that starts occluded (s4's aux1) needs its first steps to clear the cone.\n";
  if (t2.agree < t2.paper_rows)
    md << "- Table II: a scenario where Task 3 does not lower occlusion means an obstacle crossed "
          "the line of sight close to the main UAV, where rotating about it barely moves the "
          "cone (sightline's docs/model.md, \"THC\").\n";
  if (t3.agree < t3.paper_rows)
    md << "- Table III: the paper has rows where Task 2 made the error larger (one run each). "
       << (t3.full_lower == t3.rows ? "Here Task 2 lowers every error: " : "Here Task 2 lowers most errors: ")
       << "without it, Task 3 keeps the cone clear by flying the "
          "aux UAV toward the main UAV (a shorter cone), which only collision avoidance stops, "
          "about 2 m away; so the mean errors without Task 2 are about 2 m, not the paper's 0.3-0.6 m.\n";
  if (t4.agree < t4.paper_rows)
    md << "- Table IV, path length: the PID baseline gets the same information as PIC (the "
          "viewpoint and its velocity) with critically damped gains, and most of an aux UAV's "
          "path is flown by Tasks 1-3, which both variants share, so the two laws' path "
          "lengths differ modestly, in both directions. The paper's rows where PIC was longer are "
          "single runs.\n";
  if (t4o.agree < t4o.paper_rows)
    md << "- Table IV, % occluded: both variants run Task 3, which keeps both at or near 0% in "
          "most scenarios, so Task 4's law barely matters for occlusion here; the paper's PID rows "
          "were occluded 4.7-34.5% of the time.\n";
}

}  // namespace

std::string render_report(const Tables& tables, const std::vector<RunRecord>& records) {
  std::ostringstream md;
  int seeds = 0;
  for (const json* t : {&tables.los, &tables.robustness})
    for (const auto& row : *t) seeds = std::max(seeds, row.at("n").get<int>());
  int collisions_full = 0, runs_full = 0, outside_world = 0;
  for (const auto& r : records) {
    outside_world += r.steps_outside_world;
    if (r.variant == Variant::kFull) {
      ++runs_full;
      collisions_full += r.collisions;
    }
  }
  md << "# sightline: the paper's ablation tables, reproduced\n\n"
     << "Ours: mean ± half-width of the 95% Student-t confidence interval over " << seeds
     << " seeds per cell. The paper: one run per cell. *Effect* is the paired difference "
        "full − ablated over the same seeds. The scenarios are reconstructions: the paper gives "
        "no coordinates, so obstacle and waypoint positions are ours (see "
        "`experiments/scenarios/*.json`); compare directions of effects, not absolute values.\n\n"
     << "Collisions in the full variant: " << collisions_full << " steps over " << runs_full
     << " runs. Steps with a UAV outside the world box (shrunk by the UAV radius), every variant: "
     << outside_world << " over " << records.size() << " runs.\n\n";
  // Only a merge or resume with --allow-mixed-revisions gets here with more than one.
  std::set<std::string> revisions;
  for (const auto& r : records)
    if (!r.git_revision.empty()) revisions.insert(r.git_revision);
  if (revisions.size() > 1) {
    md << "Runs from " << revisions.size() << " build revisions (accepted with --allow-mixed-revisions):";
    for (const auto& rev : revisions) md << " `" << rev << "`";
    md << ".\n\n";
  }

  if (!tables.los.empty() || !tables.distance.empty() || !tables.pic.empty()) render_paper_tables(md, tables, records);
  md << render_robustness(tables.robustness, records);
  return md.str();
}

}  // namespace sightline
