#include "silodem/scene/study_findings.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "toml_reader.hpp"

namespace silodem::scene {

const StudySetting* Study::nearest(double value) const {
  const StudySetting* best = nullptr;
  double smallest = INFINITY, largest = 0.0;
  for (const auto& s : settings) {
    smallest = std::min(smallest, s.value);
    largest = std::max(largest, s.value);
    if (!best || std::abs(std::log(s.value / value)) < std::abs(std::log(best->value / value))) best = &s;
  }
  if (!best || value < smallest / 2 || value > largest * 2) return nullptr;
  return best;
}

namespace {

// A number, or nan: a metric the study could not measure for that setting.
double numberOrNan(const detail::TableReader& table, std::string_view key) {
  if (const auto* node = table.find(key); node && node->is_floating_point() && std::isnan(**node->as_floating_point()))
    return NAN;
  return table.number(key, "");
}

Study readStudy(const detail::TableReader& table, const std::string& name, const char* valueKey) {
  table.allowOnly({"scene", "seeds", "setting"});
  Study study;
  study.scene = table.string("scene");
  study.seeds = static_cast<int>(table.integer("seeds"));
  const auto& rows = table.array("setting", "an array of [[" + name + ".setting]] tables");
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto* row = rows[k].as_table();
    const std::string label = name + ".setting[" + std::to_string(k) + "]";
    if (!row) table.source().fail(table.source().at(rows[k]), label + " must be a table");
    const detail::TableReader r(table.source(), *row, "[[" + name + ".setting]]", label + ".");
    StudySetting s;
    s.label = r.string("label");
    s.value = r.positive(valueKey, "");
    s.reference = r.boolean("reference", false);
    for (const auto& [key, node] : *row) {
      const auto* errors = node.as_table();
      if (!errors) {
        if (key.str() != "label" && key.str() != valueKey && key.str() != "reference")
          r.fail(key.str(), label + "." + std::string(key.str()) + " is not a key of a study setting");
        continue;
      }
      const detail::TableReader e(table.source(), *errors, label + "." + std::string(key.str()),
                                  label + "." + std::string(key.str()) + ".");
      e.allowOnly({"error", "noise"});
      s.errors.push_back({std::string(key.str()), {numberOrNan(e, "error"), numberOrNan(e, "noise")}});
    }
    study.settings.push_back(std::move(s));
  }
  return study;
}

}  // namespace

StudyFindings readStudyFindings(const std::string& path) {
  const toml::table root = detail::parseTomlFile(path, "the study findings");
  const detail::Source src(path);
  const detail::TableReader top(src, root, "the study findings");
  top.allowOnly({"timestep_bed", "softening"});
  StudyFindings findings;
  findings.file = path;
  if (top.has("timestep_bed"))
    findings.timestep = readStudy(top.subTable("timestep_bed", "[timestep_bed]", "timestep_bed."), "timestep_bed",
                                  "dt_over_tc");
  if (top.has("softening"))
    findings.softening = readStudy(top.subTable("softening", "[softening]", "softening."), "softening", "softening");
  return findings;
}

std::string findStudyFindings(const std::string& shipped) {
  std::error_code ignored;
  return std::filesystem::exists(shipped, ignored) ? shipped : "";
}

std::string describe(const StudyError& e) {
  char text[96];
  if (!std::isfinite(e.error)) return "not measured";
  if (!std::isfinite(e.noise))
    std::snprintf(text, sizeof text, "%.2g %% (one packing: no noise estimate)", 100 * e.error);
  else if (e.resolved())
    std::snprintf(text, sizeof text, "%.2g %% ± %.2g %%", 100 * e.error, 100 * e.noise);
  else
    std::snprintf(text, sizeof text, "within the packing noise (±%.2g %%)", 100 * e.noise);
  return text;
}

}  // namespace silodem::scene
