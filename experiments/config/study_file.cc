#include "experiments/config/study_file.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/json_reader.h"
#include "core/scenario.h"
#include "experiments/analysis/pooled.h"
#include "experiments/config/controller_config.h"
#include "experiments/records/run_record.h"

namespace sightline {
namespace {

using jsonio::Reader;
using nlohmann::json;

constexpr std::size_t kMaxStudyFileBytes = 4 << 20;
constexpr std::size_t kMaxEntries = 4096;
const char* const kRunUav = "all";
const char* const kEveryAux = "aux";

std::string join(const std::vector<std::string>& xs) {
  std::string out;
  for (const auto& x : xs) out += (out.empty() ? "" : ", ") + x;
  return out;
}

// A name that is safe in file names and tables: 1-64 of [A-Za-z0-9_.-].
std::string checked_name(const Reader& r, const json& v, const std::string& path) {
  const std::string s = r.string(v, path);
  const bool ok = !s.empty() && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
  if (!ok) r.fail(path, "expected 1-64 characters of A-Z a-z 0-9 _ . -", v);
  return s;
}

std::vector<std::string> strings(const Reader& r, const json& v, const std::string& path) {
  std::vector<std::string> out;
  const json& list = r.array(v, path, kMaxEntries);
  for (std::size_t i = 0; i < list.size(); ++i) out.push_back(r.string(list[i], concat(path, "/", i)));
  return out;
}

std::vector<thc::TaskId> task_list(const Reader& r, const json& v, const std::string& path) {
  std::vector<thc::TaskId> out;
  const std::vector<std::string> names = strings(r, v, path);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::optional<thc::TaskId> t = thc::parse_task(names[i]);
    const std::string at = concat(path, "/", i);
    if (!t) r.fail(at, concat("unknown task (expected one of ", thc::task_names(), ")"), v[i]);
    if (std::find(out.begin(), out.end(), *t) != out.end()) r.fail(at, "task given twice", v[i]);
    out.push_back(*t);
  }
  return out;
}

ReachLaw reach_law(const Reader& r, const json& v, const std::string& path) {
  const std::optional<ReachLaw> law = parse_reach_law(r.string(v, path));
  if (!law) r.fail(path, "unknown law (expected \"pic\" or \"pid\")", v);
  return *law;
}

// A derived variant: `from` (a built-in or an earlier variant of the study) with its changes.
VariantSpec derived_variant(const Reader& r, const json& v, const std::string& path, const std::string& source,
                            const std::vector<VariantSpec>& earlier, const RunConfig& base) {
  r.object(v, path, {"name", "from", "what", "tasks_off", "task_order", "reach_law", "config", "factors"});
  const std::string name = checked_name(r, r.require(v, path, "name"), path + "/name");
  const json& from_v = r.require(v, path, "from");
  const std::string from = r.string(from_v, path + "/from");
  const VariantSpec* parent = find_builtin_variant(from);
  for (const VariantSpec& e : earlier)
    if (e.name == from) parent = &e;
  if (parent == nullptr) r.fail(path + "/from", concat("unknown variant (expected one of ", variant_names(), " or an earlier variant of the study)"), from_v);
  VariantSpec out = *parent;
  out.name = name;
  out.source = source;
  out.path = path;
  if (out.from.empty()) out.from = parent->name;  // the built-in at the root
  std::vector<std::string> changes;
  if (const json* off = r.find(v, "tasks_off")) {
    for (thc::TaskId t : task_list(r, *off, path + "/tasks_off"))
      if (std::find(out.aux_tasks_off.begin(), out.aux_tasks_off.end(), t) == out.aux_tasks_off.end())
        out.aux_tasks_off.push_back(t);
    changes.push_back("tasks off: " + join(strings(r, *off, path + "/tasks_off")));
  }
  if (const json* order = r.find(v, "task_order")) {
    const std::vector<thc::TaskId> tasks = task_list(r, *order, path + "/task_order");
    for (const thc::TaskInfo& t : thc::kTaskTable)
      if (std::find(tasks.begin(), tasks.end(), t.id) == tasks.end())
        r.fail(path + "/task_order", concat("must name every task once (", t.name, " is missing)"), *order);
    json names = json::array();
    for (thc::TaskId t : tasks) names.push_back(thc::to_string(t));
    out.config["thc"]["task_order"] = names;
    changes.push_back("task order: " + join(strings(r, *order, path + "/task_order")));
  }
  if (const json* law = r.find(v, "reach_law")) {
    const std::string at = path + "/reach_law";
    if (law->is_string()) {
      out.reach_main = out.reach_aux = reach_law(r, *law, at);
    } else {
      r.object(*law, at, {"main", "aux"});
      if (const json* m = r.find(*law, "main")) out.reach_main = reach_law(r, *m, at + "/main");
      if (const json* a = r.find(*law, "aux")) out.reach_aux = reach_law(r, *a, at + "/aux");
    }
    changes.push_back(concat("Task 4 by ", to_string(out.reach_main), " (main), ", to_string(out.reach_aux), " (aux)"));
  }
  if (const json* config = r.find(v, "config")) {
    if (!config->is_object()) r.fail(path + "/config", "expected an object", *config);
    if (config->contains("schema")) r.fail(path + "/config/schema", "a variant's config has no schema", (*config)["schema"]);
    out.config.merge_patch(*config);
    changes.push_back("config " + config->dump());
  }
  // Checked by the configuration reader on the study's base, as a configuration file would be.
  (void)apply_controller_config(out.config, source, base, false, path + "/config");
  if (const json* what = r.find(v, "what")) {
    out.what = r.string(*what, path + "/what");
  } else {
    out.what = changes.empty() ? concat("as ", from) : concat(from, " with ", join(changes));
  }
  return out;
}

std::vector<std::string> uav_tokens(const Reader& r, const json& v, const std::string& path) {
  std::vector<std::string> tokens = v.is_string() ? std::vector<std::string>{r.string(v, path)} : strings(r, v, path);
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const std::string& t = tokens[i];
    const std::string at = v.is_string() ? path : concat(path, "/", i);
    bool ok = t == kRunUav || t == "main" || t == kEveryAux;
    if (!ok && t.rfind("aux", 0) == 0 && t.size() > 3 && t.size() < 8)
      ok = std::all_of(t.begin() + 3, t.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }) &&
           t[3] != '0';
    if (!ok) r.fail(at, "unknown UAV (expected \"all\", \"main\", \"aux\" for every aux UAV, or a name such as \"aux3\")", json(t));
    if (std::count(tokens.begin(), tokens.begin() + static_cast<long>(i), t) > 0) r.fail(at, "UAV given twice", json(t));
  }
  if (tokens.size() > 1 && std::count(tokens.begin(), tokens.end(), kRunUav) > 0)
    r.fail(path, "\"all\" is the whole run: it takes no other UAVs", v);
  return tokens;
}

// Two variants that fly alike: the same tasks, laws, Task 3 look-ahead and effective configuration
// (task order, margins and every other key), whatever their names and derivations.
bool same_spec(const VariantSpec& a, const VariantSpec& b, const RunConfig& base) {
  std::vector<thc::TaskId> off_a = a.aux_tasks_off, off_b = b.aux_tasks_off;
  std::sort(off_a.begin(), off_a.end());
  std::sort(off_b.begin(), off_b.end());
  return off_a == off_b && a.reach_main == b.reach_main && a.reach_aux == b.reach_aux && a.los_predictive == b.los_predictive &&
         controller_config_json(effective_config(base, a)) == controller_config_json(effective_config(base, b));
}

Comparison comparison(const Reader& r, const json& v, const std::string& path, const std::vector<VariantSpec>& variants,
                      const RunConfig& base) {
  r.object(v, path, {"table", "treated", "ablated", "metrics", "uavs", "families", "text", "if_disagrees"});
  Comparison c;
  c.table = checked_name(r, r.require(v, path, "table"), path + "/table");
  if (c.table == "robustness") r.fail(path + "/table", "is the random families' table (table_robustness.json): name the comparison's own table", json(c.table));
  std::vector<std::string> names;
  for (const VariantSpec& s : variants) names.push_back(s.name);
  for (const char* role : {"treated", "ablated"}) {
    const json& x = r.require(v, path, role);
    const std::string name = r.string(x, path + "/" + role);
    if (std::find(names.begin(), names.end(), name) == names.end())
      r.fail(path + "/" + role, concat("not a variant of the study (its variants: ", join(names), ")"), x);
    (std::string(role) == "treated" ? c.treated : c.ablated) = name;
  }
  if (c.treated == c.ablated) r.fail(path + "/ablated", "is the treated variant too: a comparison needs two", json(c.ablated));
  const auto spec = [&](const std::string& name) {
    return *std::find_if(variants.begin(), variants.end(), [&](const VariantSpec& s) { return s.name == name; });
  };
  if (same_spec(spec(c.treated), spec(c.ablated), base))
    r.fail(path + "/ablated", concat("flies exactly as the treated variant ", c.treated,
                                     " (the same tasks, laws and configuration): a comparison needs two that differ"),
           json(c.ablated));
  c.uavs = uav_tokens(r, r.require(v, path, "uavs"), path + "/uavs");
  const bool whole_run = c.uavs.front() == kRunUav;
  const std::vector<std::string>& known = whole_run ? RunRecord::run_metrics() : RunRecord::uav_metrics();
  const json& metrics = r.require(v, path, "metrics");
  c.metrics = strings(r, metrics, path + "/metrics");
  for (std::size_t i = 0; i < c.metrics.size(); ++i) {
    const std::string at = concat(path, "/metrics/", i);
    if (std::find(known.begin(), known.end(), c.metrics[i]) == known.end())
      r.fail(at, concat("unknown metric for ", whole_run ? "the whole run" : "a UAV", " (expected one of ", join(known), ")"), metrics[i]);
    const std::vector<std::string>& every = RunRecord::every_uav_metrics();
    const bool aux_only = std::find(every.begin(), every.end(), c.metrics[i]) == every.end();
    if (!whole_run && aux_only && std::count(c.uavs.begin(), c.uavs.end(), "main") > 0)
      r.fail(at, "the main UAV has no such metric (an aux UAV's: name \"aux\" in uavs)", metrics[i]);
    if (std::count(c.metrics.begin(), c.metrics.begin() + static_cast<long>(i), c.metrics[i]) > 0)
      r.fail(at, "metric given twice", metrics[i]);
  }
  if (const json* f = r.find(v, "families")) {
    if (!f->is_boolean()) r.fail(path + "/families", "expected true or false", *f);
    c.families = f->get<bool>();
  }
  if (const json* t = r.find(v, "text")) c.text = r.string(*t, path + "/text");
  if (const json* t = r.find(v, "if_disagrees")) c.if_disagrees = r.string(*t, path + "/if_disagrees");
  return c;
}

// paper[scenario][uav][metric][variant] = number.
void check_paper(const Reader& r, const json& paper, const std::string& path, const std::vector<VariantSpec>& variants) {
  if (!paper.is_object()) r.fail(path, "expected an object: scenario -> UAV -> metric -> variant -> value", paper);
  for (const auto& [scenario, by_uav] : paper.items()) {
    const std::string p1 = path + "/" + jsonio::pointer_token(scenario);
    if (!by_uav.is_object()) r.fail(p1, "expected an object: UAV -> metric -> variant -> value", by_uav);
    for (const auto& [uav, by_metric] : by_uav.items()) {
      const std::string p2 = p1 + "/" + jsonio::pointer_token(uav);
      (void)uav_tokens(r, json(uav), p2);
      if (!by_metric.is_object()) r.fail(p2, "expected an object: metric -> variant -> value", by_metric);
      for (const auto& [metric, by_variant] : by_metric.items()) {
        const std::string p3 = p2 + "/" + jsonio::pointer_token(metric);
        if (!by_variant.is_object()) r.fail(p3, "expected an object: variant -> value", by_variant);
        for (const auto& [variant, value] : by_variant.items()) {
          const std::string p4 = p3 + "/" + jsonio::pointer_token(variant);
          const bool known = std::any_of(variants.begin(), variants.end(), [&](const VariantSpec& s) { return s.name == variant; });
          if (!known) r.fail(p4, "not a variant of the study", json(variant));
          (void)r.number(value, p4);
        }
      }
    }
  }
}

std::string read_text(const std::string& path) { return jsonio::read_text_file(path, kMaxStudyFileBytes); }

bool builtin_name(const std::string& name) {
  return name.find('/') == std::string::npos && std::filesystem::path(name).extension() != ".json";
}

std::string study_path(const std::string& name_or_path, const std::filesystem::path& relative_to) {
  if (builtin_name(name_or_path)) return builtin_study_dir() + "/" + name_or_path + ".json";
  const std::filesystem::path p(name_or_path);
  return (p.is_relative() && !relative_to.empty() ? relative_to / p : p).string();
}

// A scenario of the study as a sweep loads it: a built-in name as it is, a relative path from the
// study file's folder (NAME[k=v,...] keeps its parameters).
std::string scenario_path(const std::string& name, const std::filesystem::path& relative_to) {
  const std::size_t bracket = name.find('[');
  const std::string base = name.substr(0, bracket);
  const std::vector<std::string> builtins = builtin_scenario_names();
  const std::filesystem::path p(base);
  if (std::find(builtins.begin(), builtins.end(), base) != builtins.end() || !p.is_relative() || relative_to.empty()) return name;
  return (relative_to / p).string() + (bracket == std::string::npos ? "" : name.substr(bracket));
}

// The document with its `from` resolved: the parent study's document (its own `from` resolved
// first) merge-patched (RFC 7386) with this one's keys.
json resolved_document(const json& doc, const std::string& source, const std::filesystem::path& dir, int depth) {
  if (!doc.is_object() || !doc.contains("from")) return doc;
  const Reader r(source);
  const std::string from = r.string(doc.at("from"), "/from");
  if (depth >= 8) r.fail("/from", "studies derive from one another more than 8 deep (a cycle?)", doc.at("from"));
  const std::string path = study_path(from, dir);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    r.fail("/from", concat("no such study (", jsonio::one_line(path), ")"), doc.at("from"));
  const std::string shown = jsonio::one_line(path);
  json merged = resolved_document(jsonio::parse_json(read_text(path), shown), shown,
                                  std::filesystem::path(path).parent_path(), depth + 1);
  json patch = doc;
  patch.erase("from");
  merged.merge_patch(patch);
  return merged;
}

// A factor's value: a string, number, boolean or null (a level is a tuple of them).
const json& factor_value(const Reader& r, const json& v, const std::string& path) {
  if (v.is_structured()) r.fail(path, "expected a string, number, boolean or null", v);
  if (v.is_number()) (void)r.number(v, path);
  return v;
}

std::vector<StudyFactor> study_factors(const Reader& r, const json& v) {
  if (!v.is_object()) r.fail("/factors", "expected an object: factor name -> JSON pointer, \"built_in\" or {\"default\": value}", v);
  std::vector<StudyFactor> out;
  for (const auto& [name, spec] : v.items()) {
    const std::string at = "/factors/" + jsonio::pointer_token(name);
    StudyFactor f;
    f.name = checked_name(r, json(name), at);
    if (spec.is_object()) {
      r.object(spec, at, {"default"});
      f.source = StudyFactor::Source::kGiven;
      if (const json* d = r.find(spec, "default")) f.fallback = factor_value(r, *d, at + "/default");
    } else if (spec.is_string() && spec.get<std::string>() == "built_in") {
      f.source = StudyFactor::Source::kBuiltIn;
    } else {
      f.pointer = r.string(spec, at);
      try {
        if (f.pointer.empty() || f.pointer[0] != '/') throw std::invalid_argument("not a pointer");
        (void)json::json_pointer(f.pointer);
      } catch (const std::exception&) {
        r.fail(at, "expected a JSON pointer into the variant's configuration (\"/sampler/samples\"), \"built_in\" or {\"default\": value}", spec);
      }
    }
    out.push_back(std::move(f));
  }
  return out;
}

const StudyFactor* find_factor(const std::vector<StudyFactor>& factors, const std::string& name) {
  for (const StudyFactor& f : factors)
    if (f.name == name) return &f;
  return nullptr;
}

std::string factor_names(const std::vector<StudyFactor>& factors) {
  std::vector<std::string> names;
  for (const StudyFactor& f : factors) names.push_back(f.name);
  return names.empty() ? "none declared" : join(names);
}

std::string known_factor(const Reader& r, const json& v, const std::string& path, const std::vector<StudyFactor>& factors) {
  const std::string name = r.string(v, path);
  if (find_factor(factors, name) == nullptr) r.fail(path, concat("not a factor of the study (its factors: ", factor_names(factors), ")"), v);
  return name;
}

// A variant's own factor values: only kGiven factors, each a scalar.
json given_factors(const Reader& r, const json& v, const std::string& path, const std::vector<StudyFactor>& factors) {
  if (!v.is_object()) r.fail(path, "expected an object: factor name -> value", v);
  for (const auto& [name, value] : v.items()) {
    const std::string at = path + "/" + jsonio::pointer_token(name);
    const StudyFactor* f = find_factor(factors, name);
    if (f == nullptr) r.fail(at, concat("not a factor of the study (its factors: ", factor_names(factors), ")"), json(name));
    if (f->source != StudyFactor::Source::kGiven)
      r.fail(at, "this factor is read from the variant (a pointer or built_in), not given: declare it {\"default\": ...} to give it", value);
    (void)factor_value(r, value, at);
  }
  return v;
}

// A run-level metric by name or {"metric", "label", "digits"}; a UAV metric as an object with
// "uavs" and/or "reduce" (defaults "aux" and "mean").
PooledMetric pooled_metric(const Reader& r, const json& v, const std::string& path) {
  PooledMetric m;
  const auto& run = RunRecord::run_metrics();
  const auto& uav = RunRecord::uav_metrics();
  const auto has = [](const std::vector<std::string>& xs, const std::string& x) { return std::find(xs.begin(), xs.end(), x) != xs.end(); };
  const json* name_v = &v;
  if (v.is_object()) {
    r.object(v, path, {"metric", "uavs", "reduce", "label", "digits"});
    name_v = &r.require(v, path, "metric");
  }
  const std::string name_at = v.is_object() ? path + "/metric" : path;
  m.metric = r.string(*name_v, name_at);
  const bool per_uav = v.is_object() && (v.contains("uavs") || v.contains("reduce"));
  if (!per_uav) {
    if (!has(run, m.metric)) {
      if (has(uav, m.metric))
        r.fail(name_at, concat("a UAV metric: give {\"metric\": \"", m.metric, "\", \"uavs\": \"aux\", \"reduce\": \"mean\"}"), *name_v);
      r.fail(name_at, concat("unknown metric of the whole run (expected one of ", join(run), ")"), *name_v);
    }
    m.key = m.metric;
  } else {
    if (!has(uav, m.metric)) r.fail(name_at, concat("unknown UAV metric (expected one of ", join(uav), ")"), *name_v);
    m.uavs = kEveryAux;
    if (const json* u = r.find(v, "uavs")) {
      m.uavs = r.string(*u, path + "/uavs");
      if (m.uavs != kEveryAux && m.uavs != kRunUav && m.uavs != "main")
        r.fail(path + "/uavs", "expected \"aux\" (every aux UAV), \"all\" (every UAV) or \"main\"", *u);
    }
    if (m.uavs != kEveryAux && !has(RunRecord::every_uav_metrics(), m.metric))
      r.fail(path + "/uavs", "the main UAV has no such metric (an aux UAV's: \"aux\")", json(m.uavs));
    m.reduce = "mean";
    if (const json* x = r.find(v, "reduce")) {
      m.reduce = r.string(*x, path + "/reduce");
      if (m.reduce != "mean" && m.reduce != "sum" && m.reduce != "min" && m.reduce != "max")
        r.fail(path + "/reduce", "expected \"mean\", \"sum\", \"min\" or \"max\" (over the UAVs of a run)", *x);
    }
    m.key = concat(m.uavs, "_", m.reduce, "_", m.metric);
  }
  m.label = m.key;
  if (v.is_object()) {
    if (const json* d = r.find(v, "digits")) m.digits = r.integer(*d, path + "/digits", 0, 6);
    if (const json* l = r.find(v, "label")) m.label = r.string(*l, path + "/label");
  }
  return m;
}

PooledBlock pooled_block(const Reader& r, const json& v, const std::string& path, const std::vector<StudyFactor>& factors) {
  r.object(v, path, {"name", "title", "text", "over", "metrics", "baseline", "match", "only", "figure", "by_scenario", "show"});
  PooledBlock b;
  b.path = path;
  b.name = checked_name(r, r.require(v, path, "name"), path + "/name");
  b.title = b.name;
  if (const json* t = r.find(v, "title")) b.title = r.string(*t, path + "/title");
  if (const json* t = r.find(v, "text")) b.text = r.string(*t, path + "/text");
  if (const json* o = r.find(v, "over")) {
    b.over = r.string(*o, path + "/over");
    if (b.over != "instances" && b.over != "seeds")
      r.fail(path + "/over", "expected \"instances\" (random families, paired by (family, seed)) or \"seeds\" (paired by (scenario, seed))", *o);
  }
  const json& metrics = r.array(r.require(v, path, "metrics"), path + "/metrics", kMaxEntries);
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    const std::string at = concat(path, "/metrics/", i);
    b.metrics.push_back(pooled_metric(r, metrics[i], at));
    for (std::size_t j = 0; j + 1 < b.metrics.size(); ++j)
      if (b.metrics[j].key == b.metrics.back().key) r.fail(at, "metric given twice", json(b.metrics.back().key));
  }
  if (const json* base = r.find(v, "baseline")) {
    if (!base->is_object() || base->empty()) r.fail(path + "/baseline", "expected an object: factor -> the baseline level's value", *base);
    for (const auto& [name, value] : base->items()) {
      const std::string at = path + "/baseline/" + jsonio::pointer_token(name);
      (void)known_factor(r, json(name), at, factors);
      (void)factor_value(r, value, at);
    }
    b.baseline = *base;
    if (const json* m = r.find(v, "match")) {
      const std::vector<std::string> names = m->is_array() && m->empty() ? std::vector<std::string>{} : strings(r, *m, path + "/match");
      for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string at = concat(path, "/match/", i);
        (void)known_factor(r, json(names[i]), at, factors);
        if (base->contains(names[i])) r.fail(at, "the baseline fixes this factor: it cannot also be matched", json(names[i]));
        if (std::count(names.begin(), names.begin() + static_cast<long>(i), names[i]) > 0) r.fail(at, "factor given twice", json(names[i]));
      }
      b.match = names;
    } else {
      for (const StudyFactor& f : factors)
        if (!base->contains(f.name)) b.match.push_back(f.name);
    }
  } else if (r.find(v, "match") != nullptr) {
    r.fail(path + "/match", "matches levels to a baseline: give \"baseline\" too", v.at("match"));
  }
  if (const json* only = r.find(v, "only")) {
    if (!only->is_object() || only->empty()) r.fail(path + "/only", "expected an object: factor -> [values of the block's levels]", *only);
    json normalised = json::object();
    for (const auto& [name, values] : only->items()) {
      const std::string at = path + "/only/" + jsonio::pointer_token(name);
      (void)known_factor(r, json(name), at, factors);
      const json list = values.is_array() ? values : json::array({values});
      if (list.empty()) r.fail(at, "must not be empty", values);
      for (std::size_t i = 0; i < list.size(); ++i) (void)factor_value(r, list[i], values.is_array() ? concat(at, "/", i) : at);
      normalised[name] = list;
    }
    b.only = normalised;
  }
  if (const json* f = r.find(v, "figure")) {
    const std::string at = path + "/figure";
    r.object(*f, at, {"x", "series", "metrics", "log_x"});
    PooledBlock::Figure fig;
    fig.x = known_factor(r, r.require(*f, at, "x"), at + "/x", factors);
    if (const json* s = r.find(*f, "series"); s && !s->is_null()) {
      fig.series = known_factor(r, *s, at + "/series", factors);
      if (fig.series == fig.x) r.fail(at + "/series", "is the x axis too", *s);
    }
    if (const json* ms = r.find(*f, "metrics")) {
      fig.metrics = strings(r, *ms, at + "/metrics");
      for (std::size_t i = 0; i < fig.metrics.size(); ++i)
        if (std::none_of(b.metrics.begin(), b.metrics.end(), [&](const PooledMetric& m) { return m.key == fig.metrics[i]; })) {
          std::vector<std::string> keys;
          for (const PooledMetric& m : b.metrics) keys.push_back(m.key);
          r.fail(concat(at, "/metrics/", i), concat("not a metric of the block (its metrics: ", join(keys), ")"), json(fig.metrics[i]));
        }
    } else {
      for (const PooledMetric& m : b.metrics) fig.metrics.push_back(m.key);
    }
    if (const json* lx = r.find(*f, "log_x")) {
      if (!lx->is_boolean()) r.fail(at + "/log_x", "expected true or false", *lx);
      fig.log_x = lx->get<bool>();
    }
    b.figure = fig;
  }
  if (const json* bs = r.find(v, "by_scenario")) {
    if (!bs->is_boolean()) r.fail(path + "/by_scenario", "expected true or false", *bs);
    b.by_scenario = bs->get<bool>();
  }
  if (const json* show = r.find(v, "show")) {
    const std::vector<std::string> names = strings(r, *show, path + "/show");
    for (std::size_t i = 0; i < names.size(); ++i) (void)known_factor(r, json(names[i]), concat(path, "/show/", i), factors);
    b.show = names;
  }
  return b;
}

}  // namespace

std::string builtin_study_dir() {
  return (std::filesystem::path(builtin_scenario_dir()) / ".." / "studies").lexically_normal().string();
}

Study parse_study(const json& given, const std::string& source) {
  const Reader r(source);
  const json doc = resolved_document(given, source, std::filesystem::path(source).parent_path(), 0);
  r.object(doc, "", {"schema", "name", "description", "seeds", "scenarios", "variants", "comparisons", "tables", "config",
                     "factors", "pooled"});
  const json& schema = r.require(doc, "", "schema");
  if (r.string(schema, "/schema") != kStudySchema)
    r.fail("/schema", concat("unsupported schema (expected \"", kStudySchema, "\")"), schema);
  Study s;
  s.source = source;
  s.name = checked_name(r, r.require(doc, "", "name"), "/name");
  if (const json* d = r.find(doc, "description")) s.description = r.string(*d, "/description");
  s.seeds = r.integer(r.require(doc, "", "seeds"), "/seeds", 1, kMaxSeeds);

  const json& scenarios = r.array(r.require(doc, "", "scenarios"), "/scenarios", kMaxEntries);
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const std::string at = concat("/scenarios/", i);
    StudyScenario sc;
    if (scenarios[i].is_object()) {
      r.object(scenarios[i], at, {"name", "seeds"});
      sc.name = r.string(r.require(scenarios[i], at, "name"), at + "/name");
      if (const json* n = r.find(scenarios[i], "seeds")) sc.seeds = r.integer(*n, at + "/seeds", 1, kMaxSeeds);
    } else {
      sc.name = r.string(scenarios[i], at);
    }
    if (sc.name.empty()) r.fail(at, "must not be empty", scenarios[i]);
    sc.path = scenario_path(sc.name, std::filesystem::path(source).parent_path());
    for (const StudyScenario& e : s.scenarios)
      if (e.name == sc.name) r.fail(at, "scenario given twice", json(sc.name));
    s.scenarios.push_back(std::move(sc));
  }

  RunConfig base;
  if (const json* c = r.find(doc, "config")) {
    if (!c->is_object()) r.fail("/config", "expected an object", *c);
    if (c->contains("schema")) r.fail("/config/schema", "a study's config has no schema", (*c)["schema"]);
    base = apply_controller_config(*c, source, base, false, "/config");
    s.config = *c;
  }

  if (const json* f = r.find(doc, "factors")) s.factors = study_factors(r, *f);

  std::vector<VariantSpec> specs;  // the variants as they fly, checked here
  const json& variants = r.array(r.require(doc, "", "variants"), "/variants", kMaxEntries);
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const std::string at = concat("/variants/", i);
    VariantSpec v;
    if (variants[i].is_string()) {
      const VariantSpec* b = find_builtin_variant(variants[i].get<std::string>());
      if (b == nullptr)
        r.fail(at, concat("unknown variant (expected one of ", variant_names(), ", or an object with \"from\")"), variants[i]);
      v = *b;
    } else if (variants[i].is_object()) {
      v = derived_variant(r, variants[i], at, source, specs, base);
    } else {
      r.fail(at, "expected a variant name or an object with \"name\" and \"from\"", variants[i]);
    }
    if (s.variant(v.name) != nullptr) r.fail(at, "variant name given twice", json(v.name));
    if (variants[i].is_object())
      if (const json* f = r.find(variants[i], "factors")) s.given_factors[v.name] = given_factors(r, *f, at + "/factors", s.factors);
    s.variants.push_back({v.name, v.from.empty() ? v.name : v.from, v.what, v.to_json()});
    specs.push_back(std::move(v));
  }

  // study.json spells an absent analysis out as empty ({}, []).
  if (const json* pooled = r.find(doc, "pooled"); pooled && !(pooled->is_array() && pooled->empty())) {
    const json& blocks = r.array(*pooled, "/pooled", kMaxEntries);
    for (std::size_t i = 0; i < blocks.size(); ++i) {
      s.pooled.push_back(pooled_block(r, blocks[i], concat("/pooled/", i), s.factors));
      for (std::size_t j = 0; j + 1 < s.pooled.size(); ++j)
        if (s.pooled[j].name == s.pooled.back().name) r.fail(concat("/pooled/", i, "/name"), "block name given twice", json(s.pooled.back().name));
    }
  }
  // Without pooled blocks a study is its comparisons; with them, comparisons are optional.
  const json* comparisons_v = s.pooled.empty() ? &r.require(doc, "", "comparisons") : r.find(doc, "comparisons");
  const json none = json::array();
  const bool no_comparisons = comparisons_v == nullptr || (!s.pooled.empty() && comparisons_v->is_array() && comparisons_v->empty());
  const json& comparisons = no_comparisons ? none : r.array(*comparisons_v, "/comparisons", kMaxEntries);
  for (std::size_t i = 0; i < comparisons.size(); ++i) {
    s.comparisons.push_back(comparison(r, comparisons[i], concat("/comparisons/", i), specs, base));
    const std::string& t = s.comparisons.back().table;
    if (s.table(t) == nullptr) s.tables.push_back({t, t, json::object()});
  }

  if (const json* tables = r.find(doc, "tables")) {
    if (!tables->is_object()) r.fail("/tables", "expected an object: table name -> {title, paper}", *tables);
    for (const auto& [name, t] : tables->items()) {
      const std::string at = "/tables/" + jsonio::pointer_token(name);
      StudyTable* table = nullptr;
      for (StudyTable& e : s.tables)
        if (e.name == name) table = &e;
      if (table == nullptr) r.fail(at, "no comparison makes this table", json(name));
      r.object(t, at, {"title", "paper"});
      if (const json* title = r.find(t, "title")) table->title = r.string(*title, at + "/title");
      if (const json* paper = r.find(t, "paper")) {
        check_paper(r, *paper, at + "/paper", specs);
        table->paper = *paper;
      }
    }
  }
  s.levels = factor_levels(s, [&](const StudyVariant& v) {
    const auto spec = std::find_if(specs.begin(), specs.end(), [&](const VariantSpec& x) { return x.name == v.name; });
    return controller_config_json(effective_config(base, *spec));
  });
  check_pooled(s, s.levels);
  return s;
}

std::vector<VariantSpec> variant_specs(const Study& study) {
  // Each variant's spelled-out form derives from its built-in alone, checked as the file was.
  const std::string source = study.source.empty() ? "study " + study.name : study.source;
  const Reader r(source);
  const RunConfig base = apply_controller_config(study.config, source, RunConfig{}, false, "/config");
  std::vector<VariantSpec> out;
  for (std::size_t i = 0; i < study.variants.size(); ++i) {
    const StudyVariant& v = study.variants[i];
    if (v.spec.is_string()) out.push_back(parse_builtin_variant(v.name));
    else out.push_back(derived_variant(r, v.spec, concat("/variants/", i), source, {}, base));
  }
  return out;
}

VariantSpec variant_spec(const Study& study, const std::string& name) {
  for (const VariantSpec& v : variant_specs(study))
    if (v.name == name) return v;
  std::vector<std::string> names;
  for (const StudyVariant& v : study.variants) names.push_back(v.name);
  throw InputError(concat("--variant: not a variant of study ", study.name, " (got '", name, "'; expected one of ", join(names), ")"));
}

Study load_study(const std::string& name_or_path) {
  const bool builtin = builtin_name(name_or_path);
  const std::string path = study_path(name_or_path, {});
  std::error_code ec;
  if (builtin && !std::filesystem::exists(path, ec)) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(builtin_study_dir(), ec))
      if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
    std::sort(names.begin(), names.end());
    throw InputError(concat(jsonio::one_line(name_or_path), ": no such file, and not a built-in study (",
                            join(names), ")"));
  }
  const std::string shown = jsonio::one_line(path);
  return parse_study(jsonio::parse_json(read_text(path), shown), shown);
}

}  // namespace sightline
