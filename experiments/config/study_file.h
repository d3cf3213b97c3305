// Reading a study file (`sightline.study/1`, docs/experiments.md, "Studies"): every variant
// resolved and checked as the controllers will fly it, every comparison and pooled block
// checked, into the Study the analysis reads (experiments/analysis/study.h); and the variants'
// specs a sweep flies.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/analysis/study.h"
#include "experiments/loop/variant.h"

namespace sightline {

/// Reads a study from a file, or a built-in one by name (`paper`: experiments/studies/paper.json).
/// Unknown keys (with a did-you-mean), wrong types, empty lists, unknown or duplicate
/// variants, unknown tasks, metrics or reach laws, bad `config` overrides, bad pooled blocks
/// and a wrong schema throw a one-line InputError naming the file, the full JSON path and the value.
Study load_study(const std::string& name_or_path);
/// The same from a parsed document; `source` names it in errors.
Study parse_study(const nlohmann::json& doc, const std::string& source);

/// The folder of the built-in studies (beside the built-in scenarios).
std::string builtin_study_dir();

/// The study's variants as the closed loop flies them, in the study's order, each naming the
/// study's file and its /variants/<i> for messages.
std::vector<VariantSpec> variant_specs(const Study& study);
/// One of them by name; an InputError naming the study's variants when it has none so named.
VariantSpec variant_spec(const Study& study, const std::string& name);

}  // namespace sightline
