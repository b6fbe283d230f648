// [simulation], [output] with [output.wall_stress], and the view options of [output.render] and render
// stages.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "silodem/scene/view_options.hpp"
#include "scene_parser.hpp"

namespace silodem::scene::detail {

namespace {

// A view option's TOML value as the text the command line would give.
std::string viewText(const toml::node& node) {
  auto number = [](const toml::node& n) -> std::string {
    if (const auto i = n.value_exact<std::int64_t>()) return std::to_string(*i);
    if (const auto d = n.value_exact<double>()) return formatNumber(*d, 17);
    if (const auto b = n.value_exact<bool>()) return *b ? "true" : "false";
    if (const auto s = n.value_exact<std::string>()) return *s;
    return "?";
  };
  if (const auto* array = node.as_array()) {
    std::string text;
    for (const auto& item : *array) {
      if (!text.empty()) text += ',';
      text += number(item);
    }
    return text;
  }
  if (const auto* table = node.as_table()) {  // clip = { min = [...], max = [...] }
    const toml::node* min = table->get("min");
    const toml::node* max = table->get("max");
    if (!min || !max || table->size() != 2) return "{...}";
    return viewText(*min) + "," + viewText(*max);
  }
  return number(node);
}

}  // namespace

void SceneParser::parseSimulation(const TableReader& t) {
  t.allowOnly({"dt", "gravity", "domain", "seed", "skin", "rebalance_threshold"});
  Simulation& s = scene_.simulation;
  s.where = t.where();
  s.dt = t.number("dt", "s");
  dtWhere_ = t.whereValue("dt");
  if (!(s.dt > 0)) t.fail("dt", "dt must be > 0 s, got " + formatNumber(s.dt, 6));
  s.gravity = t.vec3("gravity", "m/s²", Vec3::Zero());
  const TableReader domain = t.subTable("domain", "domain", "domain.");
  domain.allowOnly({"min", "max"});
  s.domain = readBox(domain);
  const std::int64_t seed = t.integer("seed", 1);
  if (seed < 0) t.fail("seed", "seed must be >= 0, got " + std::to_string(seed));
  s.seed = static_cast<std::uint64_t>(seed);
  if (t.has("rebalance_threshold")) {
    s.rebalanceThreshold = t.number("rebalance_threshold", "");
    if (!(s.rebalanceThreshold >= 1.0))
      t.fail("rebalance_threshold", "rebalance_threshold must be >= 1 (max/mean work per rank; default 1.10), got " +
                                        formatNumber(s.rebalanceThreshold, 6));
  }
  if (t.has("skin")) {
    s.skin = t.number("skin", "m");
    if (s.skin < 0)
      t.fail("skin",
             "skin must be >= 0 m (omit it for the default, 0.1 × the largest diameter, at most the smallest "
             "diameter), got " +
                 formatNumber(s.skin, 6));
  }
}

void SceneParser::parseOutput(const TableReader& t) {
  t.allowOnly({"file", "snapshot_every", "series_every", "checkpoint_every", "checkpoint_file", "wall_stress",
               "contacts", "contacts_every", "render_every", "render"});
  Output& o = scene_.output;
  o.where = t.where();
  o.file = t.string("file");
  if (o.file.empty()) t.fail("file", "file must not be empty (leave out [output] to write no file)");
  o.snapshotEvery = t.nonNegative("snapshot_every", "s", 0.0);
  o.seriesEvery = t.nonNegative("series_every", "s", 0.0);
  o.checkpointEvery = t.nonNegative("checkpoint_every", "s", 0.0);
  o.checkpointFile = t.string("checkpoint_file", "");
  if (t.has("checkpoint_file") && o.checkpointFile.empty())
    t.fail("checkpoint_file", "checkpoint_file must not be empty");
  if (o.checkpointFile == o.file)
    t.fail("checkpoint_file", "checkpoint_file must differ from file (\"" + o.file + "\")");
  if (t.has("wall_stress"))
    wallStressTable_ = &t.subTable("wall_stress", "[output.wall_stress]", "wall_stress.").table();
  o.contacts = t.boolean("contacts", false);
  o.contactsEvery = t.nonNegative("contacts_every", "s", 0.0);
  if (t.has("contacts_every")) {
    if (!o.contacts) t.fail("contacts_every", "contacts_every needs contacts = true");
    const double ratio = o.snapshotEvery > 0.0 ? o.contactsEvery / o.snapshotEvery : 0.0;
    if (!(ratio >= 1.0) || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
      t.fail("contacts_every", "contacts_every must be a whole multiple of snapshot_every (" +
                                   formatNumber(o.snapshotEvery, 6) + " s): the snapshots that store contacts, got " +
                                   formatNumber(o.contactsEvery, 6));
  }
  o.renderEvery = t.nonNegative("render_every", "s", 0.0);
  const std::string stem = o.file.size() > 3 && o.file.ends_with(".h5") ? o.file.substr(0, o.file.size() - 3) : o.file;
  o.renderFile = stem + "_frame";
  if (t.has("render")) {
    const TableReader r = t.subTable("render", "[output.render]", "render.");
    o.renderFile = readView(r, o.renderView, false).value_or(o.renderFile);
    if (o.renderEvery == 0.0) t.fail("render", "[output.render] needs [output] render_every > 0 (s between pictures)");
  } else if (o.renderEvery > 0.0) {
    t.fail("render_every",
           "render_every needs an [output.render] table (the view: camera, color, ...; {} for the defaults)");
  }
}

// View options of a render stage or [output.render], and its `file` (required for a stage).
std::optional<std::string> SceneParser::readView(const TableReader& r, render::ViewOptions& view,
                                                 bool fileRequired) const {
  std::optional<std::string> file;
  for (const auto& [key, node] : r.table()) {
    const std::string name(key.str());
    if (name == "file") {
      file = r.string("file");
      if (file->empty()) r.fail("file", r.label("file") + " must not be empty");
      continue;
    }
    applyViewOption(view, name, viewText(node), src_.at(node), r.label(name));
    if (name == "color_walls" && view.wallColor == render::WallColor::Pressure)
      src_.fail(src_.at(node), r.label(name) + " = \"pressure\" colours the walls by the load maps a run has "
                                                "written: draw them from the file, silodem render OUT.h5 "
                                                "--color-walls pressure");
  }
  if (fileRequired && !file) r.missing("file", "the PNG file to write");
  return file;
}

// After the walls: the profile walls are named.
void SceneParser::parseWallStress() {
  if (!wallStressTable_) return;
  const TableReader t(src_, *wallStressTable_, "[output.wall_stress]", "wall_stress.");
  t.allowOnly({"bins", "z_min", "z_max", "window", "profile_walls", "map"});
  WallStress& w = scene_.output.wallStress;
  w.where = t.where();
  if (scene_.walls.empty()) src_.fail(t.where(), "[output.wall_stress] needs walls, but the scene has none");
  const std::int64_t bins = t.integer("bins");
  if (bins < 1 || bins > 100000) t.fail("bins", "wall_stress.bins must be in 1..100000, got " + std::to_string(bins));
  w.bins = static_cast<int>(bins);
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const auto& wall : scene_.walls)
    for (const auto& v : wall.vertices) {
      low = std::min(low, v.z());
      high = std::max(high, v.z());
    }
  w.zMin = t.number("z_min", "m", low);
  w.zMax = t.number("z_max", "m", high);
  if (!(w.zMax > w.zMin))
    t.fail(t.has("z_max") ? "z_max" : "z_min", "wall_stress.z_max = " + formatNumber(w.zMax, 6) +
                                                   " m must be above wall_stress.z_min = " + formatNumber(w.zMin, 6) +
                                                   " m");
  const double series = scene_.output.seriesEvery;
  w.window = t.nonNegative("window", "s", series);
  if (t.has("window")) {
    if (!(series > 0))
      t.fail("window",
             "wall_stress.window needs [output] series_every > 0 (the window is a whole number of series "
             "intervals)");
    const double ratio = w.window / series;
    if (ratio < 0.5 || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio)
      t.fail("window", "wall_stress.window = " + formatNumber(w.window, 6) +
                           " s must be a whole number of series intervals (series_every = " + formatNumber(series, 6) +
                           " s)");
  }
  if (t.has("map")) {
    const TableReader map = t.subTable("map", "wall_stress.map", "wall_stress.map.");
    map.allowOnly({"rows", "columns"});
    for (auto [key, cells] : {std::pair{"rows", &w.mapRows}, std::pair{"columns", &w.mapColumns}}) {
      const std::int64_t n = map.integer(key);
      if (n < 1 || n > 1000)
        map.fail(key, std::string("wall_stress.map.") + key + " must be in 1..1000, got " + std::to_string(n));
      *cells = static_cast<int>(n);
    }
  }
  if (t.has("profile_walls")) {
    const SwitchWallsAction named = parseSwitch(t, "profile_walls");
    w.profileWalls = named.walls;
  } else {
    for (const auto& group : scene_.wallGroups)
      if (group.name == "bin") w.profileWalls = group.walls;
    if (w.profileWalls.empty())
      for (std::size_t i = 0; i < scene_.walls.size(); ++i) w.profileWalls.push_back(static_cast<int>(i));
  }
}

}  // namespace silodem::scene::detail
