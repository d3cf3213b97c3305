#include "experiments/analysis/study.h"

#include <algorithm>

#include "core/json_reader.h"
#include "experiments/records/content_hash.h"

namespace sightline {
namespace {

using jsonio::Reader;
using nlohmann::json;

const char* const kRunUav = "all";
const char* const kEveryAux = "aux";

}  // namespace

const StudyVariant* Study::variant(const std::string& name) const {
  for (const StudyVariant& v : variants)
    if (v.name == name) return &v;
  return nullptr;
}

const StudyTable* Study::table(const std::string& name) const {
  for (const StudyTable& t : tables)
    if (t.name == name) return &t;
  return nullptr;
}

std::optional<double> Study::paper_value(const std::string& table_name, const std::string& scenario,
                                         const std::string& uav, const std::string& metric,
                                         const std::string& variant_name) const {
  const StudyTable* t = table(table_name);
  if (t == nullptr) return std::nullopt;
  const json::json_pointer at("/" + jsonio::pointer_token(scenario) + "/" + jsonio::pointer_token(uav.empty() ? kRunUav : uav) +
                              "/" + jsonio::pointer_token(metric) + "/" + jsonio::pointer_token(variant_name));
  if (!t->paper.contains(at)) return std::nullopt;
  return t->paper.at(at).get<double>();
}

json Study::to_json() const {
  json scen = json::array();
  for (const StudyScenario& s : scenarios)
    scen.push_back(s.seeds ? json{{"name", s.name}, {"seeds", *s.seeds}} : json(s.name));
  json vars = json::array();
  for (const StudyVariant& v : variants) {
    vars.push_back(v.spec);
    if (given_factors.contains(v.name)) vars.back()["factors"] = given_factors.at(v.name);
  }
  json comps = json::array();
  for (const Comparison& c : comparisons)
    comps.push_back({{"table", c.table}, {"treated", c.treated}, {"ablated", c.ablated}, {"metrics", c.metrics},
                     {"uavs", c.uavs}, {"families", c.families}, {"text", c.text}, {"if_disagrees", c.if_disagrees}});
  json tabs = json::object();
  for (const StudyTable& t : tables) tabs[t.name] = {{"title", t.title}, {"paper", t.paper}};
  return {{"schema", kStudySchema}, {"name", name},        {"description", description}, {"seeds", seeds},
          {"scenarios", scen},      {"variants", vars},    {"comparisons", comps},       {"tables", tabs},
          {"config", config},       {"factors", factors_json()}, {"pooled", pooled_json()}};
}

json Study::factors_json() const {
  json out = json::object();
  for (const StudyFactor& f : factors) {
    if (f.source == StudyFactor::Source::kPointer) out[f.name] = f.pointer;
    else if (f.source == StudyFactor::Source::kBuiltIn) out[f.name] = "built_in";
    else out[f.name] = {{"default", f.fallback}};
  }
  return out;
}

json Study::pooled_json() const {
  json out = json::array();
  for (const PooledBlock& b : pooled) {
    json metrics = json::array();
    for (const PooledMetric& m : b.metrics) {
      json x = {{"metric", m.metric}, {"label", m.label}, {"digits", m.digits}};
      if (!m.uavs.empty()) x["uavs"] = m.uavs, x["reduce"] = m.reduce;
      metrics.push_back(x);
    }
    json block = {{"name", b.name}, {"title", b.title}, {"text", b.text}, {"over", b.over}, {"metrics", metrics},
                  {"by_scenario", b.by_scenario}};
    if (!b.baseline.is_null()) block["baseline"] = b.baseline, block["match"] = b.match;
    if (!b.only.is_null()) block["only"] = b.only;
    if (!b.show.empty()) block["show"] = b.show;
    if (b.figure)
      block["figure"] = {{"x", b.figure->x}, {"series", b.figure->series.empty() ? json(nullptr) : json(b.figure->series)},
                         {"metrics", b.figure->metrics}, {"log_x", b.figure->log_x}};
    out.push_back(block);
  }
  return out;
}

std::string Study::hash() const {
  // Not the seeds: a resume with more seeds adds runs to the same study.
  json doc = to_json();
  doc.erase("seeds");
  doc.erase("factors");  // the analysis: it reads the runs, it does not change them
  doc.erase("pooled");
  for (json& v : doc["variants"])
    if (v.is_object()) v.erase("factors");
  for (json& s : doc["scenarios"])
    if (s.is_object()) s.erase("seeds");
  return content_hash(doc);
}

void check_study_uavs(const Study& study, const std::string& source, const std::vector<int>& aux_counts) {
  const int most = aux_counts.empty() ? 0 : *std::max_element(aux_counts.begin(), aux_counts.end());
  const Reader r(source);
  for (std::size_t i = 0; i < study.comparisons.size(); ++i)
    for (std::size_t j = 0; j < study.comparisons[i].uavs.size(); ++j) {
      const std::string& u = study.comparisons[i].uavs[j];
      if (u.rfind("aux", 0) != 0 || u == kEveryAux) continue;
      if (std::stoi(u.substr(3)) > most)
        r.fail(concat("/comparisons/", i, "/uavs/", j), concat("no scenario of the study has this UAV (the most aux UAVs: ", most, ")"), json(u));
    }
}

}  // namespace sightline
