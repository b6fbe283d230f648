// [[stage]]: which action a stage holds, and the run, source, remove, activate/deactivate and render
// actions (create: parse_create.cpp).
#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "silodem/core/sphere.hpp"
#include "scene_parser.hpp"

namespace silodem::scene::detail {

void SceneParser::parseStage(const TableReader& t) {
  static const std::vector<std::string_view> actions = {"create", "source", "remove", "activate",
                                                        "deactivate", "run", "render", "move"};
  t.allowOnly({"create", "source", "remove", "activate", "deactivate", "run", "render", "move"});
  std::vector<std::string_view> present;
  for (auto a : actions)
    if (t.has(a)) present.push_back(a);
  std::sort(present.begin(), present.end(),
            [&](std::string_view a, std::string_view b) { return before(t.whereKey(a), t.whereKey(b)); });
  if (present.empty())
    src_.fail(t.where(),
              "[[stage]] has no action; give exactly one of create, source, remove, activate, deactivate, run, render, "
              "move");
  if (present.size() > 1)
    src_.fail(t.whereKey(present[1]), "[[stage]] has two actions, '" + std::string(present[0]) + "' and '" +
                                          std::string(present[1]) +
                                          "'; give each action its own [[stage]] (they run in order)");
  const std::string_view action = present[0];
  Stage stage;
  stage.where = t.whereValue(action);
  if (action == "create") {
    stage.action = parseCreate(t.subTable("create", "create", ""), stage.where);
  } else if (action == "remove") {
    const TableReader r = t.subTable("remove", "remove", "");
    r.allowOnly({"region"});
    const TableReader region = r.subTable("region", "remove.region", "region.");
    region.allowOnly({"min", "max"});
    stage.action = RemoveAction{readBox(region)};
  } else if (action == "activate" || action == "deactivate") {
    stage.action = parseSwitch(t, action);
  } else if (action == "source") {
    stage.action = parseSource(t.subTable("source", "source", ""), stage.where);
  } else if (action == "move") {
    stage.action = parseMove(t);
  } else if (action == "render") {
    RenderAction render;
    render.file = *readView(t.subTable("render", "render", "render."), render.view, true);
    stage.action = std::move(render);
  } else {
    stage.action = parseRun(t);
  }
  scene_.stages.push_back(std::move(stage));
}

// run = 0.5, or run = { until_settled = 1e-7, max_time = 2.0 }.
RunAction SceneParser::parseRun(const TableReader& t) const {
  RunAction run;
  const toml::node& value = t.require("run", "a time in s, or { until_settled, max_time }");
  if (const auto* table = value.as_table()) {
    const TableReader r(src_, *table, "run", "run.");
    r.allowOnly({"until_settled", "max_time"});
    run.settledEnergy = r.positive("until_settled", "J");
    run.duration = r.positive("max_time", "s");
    return run;
  }
  if (!value.is_number())
    src_.fail(src_.at(value),
              "run must be a time in s or a table { until_settled = J per particle, max_time = s }, got " +
                  detail::typeName(value));
  run.duration = t.number("run", "s");
  if (!(run.duration > 0))
    t.fail("run", "run must be > 0 s (the simulated time to advance), got " + formatNumber(run.duration, 6));
  return run;
}

// radius = 0.002 | { min, max } | { mean, std, min, max } | { sizes, fractions | mass_fractions }.
RadiusDistribution SceneParser::parseRadiusDistribution(const TableReader& c) const {
  RadiusDistribution d;
  const toml::node& radius =
      c.require("radius", "a number in m, { min, max }, { mean, std, min, max } or { sizes, fractions }");
  const auto* table = radius.as_table();
  if (!table) {
    if (!radius.is_number())
      src_.fail(src_.at(radius),
                "radius must be a number (m) or a table ({ min, max }, { mean, std, min, max } or "
                "{ sizes, fractions }), got " +
                    detail::typeName(radius));
    d.min = d.max = c.positive("radius", "m");
    return d;
  }
  const TableReader r(src_, *table, "radius", "radius.");
  r.allowOnly({"min", "max", "mean", "std", "sizes", "fractions", "mass_fractions"});
  if (r.has("sizes")) {
    r.allowOnly({"sizes", "fractions", "mass_fractions"});
    d.kind = RadiusDistribution::Kind::Table;
    const toml::array& sizes = r.array("sizes", "an array of radii in m");
    if (sizes.empty()) r.fail("sizes", "radius.sizes must list at least one radius");
    const bool byMass = r.has("mass_fractions");
    if (byMass && r.has("fractions"))
      r.fail("mass_fractions", "give either radius.fractions (by number) or radius.mass_fractions, not both");
    if (!byMass && !r.has("fractions")) r.missing("fractions", "number fractions, one per size (or mass_fractions)");
    const std::string fractionsKey = byMass ? "mass_fractions" : "fractions";
    const toml::array& fractions = r.array(fractionsKey, "an array of fractions, one per size");
    if (fractions.size() != sizes.size())
      r.fail(fractionsKey, "radius." + fractionsKey + " has " + std::to_string(fractions.size()) +
                               " entries but radius.sizes has " + std::to_string(sizes.size()) + "; give one per size");
    std::vector<double> weights;
    double total = 0.0;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      const double size = detail::numberOf(src_, sizes[i], "radius.sizes[" + std::to_string(i) + "]", "m");
      if (!(size > 0)) src_.fail(src_.at(sizes[i]), "radius.sizes[" + std::to_string(i) + "] must be > 0 m");
      double f = detail::numberOf(src_, fractions[i], "radius." + fractionsKey + "[" + std::to_string(i) + "]", "");
      if (!(f >= 0))
        src_.fail(src_.at(fractions[i]), "radius." + fractionsKey + "[" + std::to_string(i) + "] must be >= 0");
      d.sizes.push_back(size);
      if (byMass) f /= size * size * size;  // a particle's mass grows as r³
      weights.push_back(f);
      total += f;
    }
    if (!(total > 0)) r.fail(fractionsKey, "radius." + fractionsKey + " must not all be zero");
    double running = 0.0;
    for (double w : weights) d.cumulative.push_back(running += w / total);
    d.cumulative.back() = 1.0;
    d.min = *std::min_element(d.sizes.begin(), d.sizes.end());
    d.max = *std::max_element(d.sizes.begin(), d.sizes.end());
    return d;
  }
  d.min = r.positive("min", "m");
  d.max = r.positive("max", "m");
  if (d.min > d.max)
    r.fail("min", "radius.min = " + formatNumber(d.min, 6) +
                      " m is larger than radius.max = " + formatNumber(d.max, 6) + " m");
  if (r.has("mean") || r.has("std")) {
    d.kind = RadiusDistribution::Kind::Normal;
    d.mean = r.positive("mean", "m");
    d.stddev = r.nonNegative("std", "m", 0.0);
    if (!r.has("std")) r.missing("std", "the standard deviation in m");
    if (d.mean < d.min || d.mean > d.max)
      r.fail("mean", "radius.mean = " + formatNumber(d.mean, 6) + " m must lie in [min, max] = [" +
                         formatNumber(d.min, 6) + ", " + formatNumber(d.max, 6) + "] m");
  } else {
    d.kind = d.min == d.max ? RadiusDistribution::Kind::Fixed : RadiusDistribution::Kind::Uniform;
  }
  return d;
}

SourceAction SceneParser::parseSource(const TableReader& c, const SourceLocation& stageWhere) {
  c.allowOnly({"name", "region", "rate", "mass_rate", "count", "mass", "radius", "material", "velocity", "interval"});
  SourceAction s;
  s.where = c.where();
  s.name = c.string("name", "source");
  const TableReader region = c.subTable("region", "source.region", "region.");
  region.allowOnly({"min", "max"});
  s.region = readBox(region);
  requireInsideDomain(s.region, c.whereValue("region"), "the source region");
  if (c.has("rate") == c.has("mass_rate"))
    src_.fail(c.has("rate") ? c.whereKey("mass_rate") : c.where(),
              "source needs exactly one of rate (particles/s) or mass_rate (kg/s)");
  s.rateIsMass = c.has("mass_rate");
  s.rate = c.positive(s.rateIsMass ? "mass_rate" : "rate", s.rateIsMass ? "kg/s" : "1/s");
  if (!c.has("count") && !c.has("mass"))
    src_.fail(c.where(), "source needs a limit: count (particles) or mass (kg), or both (it stops at the first)");
  if (c.has("count")) {
    s.count = c.integer("count");
    if (s.count <= 0) c.fail("count", "source.count must be > 0, got " + std::to_string(s.count));
  }
  if (c.has("mass")) s.mass = c.positive("mass", "kg");
  s.radius = parseRadiusDistribution(c);
  for (int i = 0; i < 3; ++i)
    if (!(s.region.max[i] - s.region.min[i] > 2.0 * s.radius.max))
      region.fail("max", "the source region is " + formatNumber(s.region.max[i] - s.region.min[i]) + " m wide along " +
                             kAxis[i] + ", not wider than the largest diameter " + formatNumber(2.0 * s.radius.max) +
                             " m (whole spheres are placed inside it)");
  s.material = materialOf(c, "material");
  s.velocity = c.vec3("velocity", "m/s", Vec3::Zero());
  s.interval = c.nonNegative("interval", "s", 0.0);
  double estimate = static_cast<double>(s.count);
  if (s.mass > 0) {
    const double smallest = sphereMass(scene_.materials[s.material].density, s.radius.min);
    estimate = s.count > 0 ? std::min<double>(estimate, s.mass / smallest) : s.mass / smallest;
  }
  noteParticleMaterial(s.material, stageWhere, std::max(2.0, estimate));
  return s;
}

SwitchWallsAction SceneParser::parseSwitch(const TableReader& t, std::string_view action) const {
  SwitchWallsAction s;
  s.activate = action == "activate";
  s.walls = wallsNamed(t, action);
  return s;
}

// A wall or wall group name, or an array of them, as wall indices in the order named; a wall named
// twice, alone and in a group, counts once.
std::vector<int> SceneParser::wallsNamed(const TableReader& t, std::string_view key) const {
  const toml::node& value = t.require(key, "a wall or wall group name, or an array of them");
  std::vector<const toml::node*> names;
  if (const auto* list = value.as_array()) {
    for (const auto& n : *list) names.push_back(&n);
  } else if (value.is_string()) {
    names.push_back(&value);
  } else {
    t.fail(key, t.label(key) + " must be a wall or wall group name, or an array of them; got " + detail::typeName(value));
  }
  if (names.empty()) t.fail(key, t.label(key) + " must name at least one wall");
  std::vector<std::string> known;
  std::vector<std::string_view> knownViews;
  for (const auto& w : scene_.walls) {
    known.push_back(w.name);
    knownViews.push_back(w.name);
  }
  std::vector<std::string> groups;
  for (const auto& g : scene_.wallGroups) {
    groups.push_back(g.name);
    knownViews.push_back(g.name);
  }
  std::vector<int> walls;
  std::vector<bool> named(scene_.walls.size(), false);
  auto add = [&](int wall) {
    if (!named[wall]) walls.push_back(wall);
    named[wall] = true;
  };
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string label = value.is_array() ? t.label(key) + "[" + std::to_string(i) + "]" : t.label(key);
    const std::string name = detail::stringOf(src_, *names[i], label);
    if (const auto it = std::find(known.begin(), known.end(), name); it != known.end()) {
      add(static_cast<int>(it - known.begin()));
    } else if (const auto g = std::find(groups.begin(), groups.end(), name); g != groups.end()) {
      for (int wall : scene_.wallGroups[g - groups.begin()].walls) add(wall);
    } else {
      std::string message = "unknown wall \"" + name + "\"";
      const std::string suggestion = detail::closestMatch(name, knownViews);
      if (!suggestion.empty()) message += "; did you mean \"" + suggestion + "\"?";
      // A mesh brings a wall per triangle: list a few.
      constexpr std::size_t listed = 20;
      std::vector<std::string> shown(known.begin(), known.begin() + std::min(listed, known.size()));
      message += " (walls defined: " + quotedList(shown, "none");
      if (known.size() > listed) message += " and " + std::to_string(known.size() - listed) + " more";
      if (!groups.empty()) message += "; wall groups: " + quotedList(groups);
      message += ")";
      src_.fail(src_.at(*names[i]), message);
    }
  }
  return walls;
}

}  // namespace silodem::scene::detail
