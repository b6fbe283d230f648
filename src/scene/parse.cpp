#include "silodem/scene/parse.hpp"
#include "silodem/scene/view_options.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <unordered_map>

#include <Eigen/Geometry>  // cross()

#include "silodem/scene/composition.hpp"
#include "silodem/scene/lattice.hpp"
#include "silodem/scene/timestep.hpp"
#include "generated_walls.hpp"
#include "toml_reader.hpp"

namespace silodem::scene {
namespace {

using detail::formatNumber;
using detail::formatNumberDown;
using detail::formatVec;
using detail::lineOf;
using detail::quotedList;
using detail::Source;
using detail::TableReader;

const char* const kAxis[] = {"x", "y", "z"};

bool before(const SourceLocation& a, const SourceLocation& b) {
  return a.line < b.line || (a.line == b.line && a.column < b.column);
}

// A string value that must be one of `allowed` (required when there is no fallback); suggests the
// nearest on a typo.
std::string choiceOf(const TableReader& t, std::string_view key, const std::vector<std::string_view>& allowed,
                     std::optional<std::string_view> fallback = std::nullopt) {
  const std::string value = fallback ? t.string(key, *fallback) : t.string(key);
  if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return value;
  std::string message = t.label(key) + " must be ";
  for (std::size_t i = 0; i < allowed.size(); ++i)
    message += (i == 0 ? "\"" : i + 1 == allowed.size() ? " or \"" : ", \"") + std::string(allowed[i]) + "\"";
  message += ", got \"" + value + "\"";
  const std::string suggestion = detail::closestMatch(value, allowed);
  if (!suggestion.empty()) message += "; did you mean \"" + suggestion + "\"?";
  t.fail(key, message);
}

class SceneParser {
 public:
  SceneParser(const toml::table& root, const std::string& path) : src_(path), root_(src_, root, "the scene file") {
    scene_.path = path;
  }

  Scene parse() {
    root_.allowOnly({"simulation", "output", "material", "contact", "wall", "silo", "mesh", "stage"});
    if (!root_.has("simulation")) src_.fail(rootWhere(), "the scene has no [simulation] table (it sets dt and domain)");
    parseSimulation(root_.subTable("simulation", "[simulation]", ""));
    if (root_.has("output")) parseOutput(root_.subTable("output", "[output]", ""));
    for (const auto* t : tableArray("material")) parseMaterial(TableReader(src_, *t, "[[material]]"));
    for (const auto* t : tableArray("contact")) parseContact(TableReader(src_, *t, "[[contact]]"));
    for (const auto* t : tableArray("wall")) parseWall(TableReader(src_, *t, "[[wall]]"));
    const detail::MaterialLookup lookup = [this](const TableReader& t, std::string_view key) {
      return materialOf(t, key);
    };
    if (root_.has("silo")) detail::addSilo(root_.subTable("silo", "[silo]", ""), lookup, scene_);
    for (const auto* t : tableArray("mesh")) detail::addMesh(TableReader(src_, *t, "[[mesh]]"), lookup, scene_);
    parseWallStress();
    for (const auto* t : tableArray("stage")) parseStage(TableReader(src_, *t, "[[stage]]"));
    checkContactCoverage();
    // Last, so that every other problem is reported first with its own location.
    checkTimeStep();
    return std::move(scene_);
  }

 private:
  SourceLocation rootWhere() const {
    SourceLocation w = root_.where();
    if (w.line == 0) w.line = w.column = 1;
    return w;
  }

  // [[name]] (or name = [ {...}, ... ]): an array whose elements are all tables.
  std::vector<const toml::table*> tableArray(std::string_view key) const {
    std::vector<const toml::table*> out;
    const auto* n = root_.find(key);
    if (!n) return out;
    const auto* arr = n->as_array();
    if (!arr)
      src_.fail(src_.at(*n), std::string(key) + " must be an array of tables ([[" + std::string(key) + "]]), got " +
                                 detail::typeName(*n));
    for (const auto& e : *arr) {
      const auto* t = e.as_table();
      if (!t)
        src_.fail(src_.at(e), "each " + std::string(key) + " must be a table ([[" + std::string(key) + "]]), got " +
                                  detail::typeName(e));
      out.push_back(t);
    }
    return out;
  }

  // --- boxes -------------------------------------------------------------------------------------

  Box readBox(const TableReader& t) const {
    Box b;
    b.min = t.vec3("min", "m");
    b.max = t.vec3("max", "m");
    for (int i = 0; i < 3; ++i)
      if (!(b.min[i] < b.max[i]))
        t.fail("max", t.label("max") + " must be greater than " + t.label("min") + " in x, y and z; got " +
                          t.label("min") + "." + kAxis[i] + " = " + formatNumber(b.min[i], 6) + " >= " + t.label("max") +
                          "." + kAxis[i] + " = " + formatNumber(b.max[i], 6));
    return b;
  }

  std::string domainText() const {
    return formatVec(scene_.simulation.domain.min) + " to " + formatVec(scene_.simulation.domain.max);
  }

  void requireInsideDomain(const Box& b, const SourceLocation& where, const std::string& what) const {
    const Box& d = scene_.simulation.domain;
    for (int i = 0; i < 3; ++i) {
      if (b.min[i] < d.min[i])
        src_.fail(where, what + " is not inside the domain: min." + kAxis[i] + " = " + formatNumber(b.min[i], 6) +
                             " m < domain min." + kAxis[i] + " = " + formatNumber(d.min[i], 6) + " m (domain " +
                             domainText() + ")");
      if (b.max[i] > d.max[i])
        src_.fail(where, what + " is not inside the domain: max." + kAxis[i] + " = " + formatNumber(b.max[i], 6) +
                             " m > domain max." + kAxis[i] + " = " + formatNumber(d.max[i], 6) + " m (domain " +
                             domainText() + ")");
    }
  }

  // --- sections ----------------------------------------------------------------------------------

  void parseSimulation(const TableReader& t) {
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
        t.fail("skin", "skin must be >= 0 m (omit it for the default, 0.1 × the largest diameter, at most the smallest diameter), got " +
                           formatNumber(s.skin, 6));
    }
  }

  void parseOutput(const TableReader& t) {
    t.allowOnly({"file", "snapshot_every", "series_every", "checkpoint_every", "checkpoint_file", "wall_stress",
                 "contacts", "render_every", "render"});
    Output& o = scene_.output;
    o.where = t.where();
    o.file = t.string("file");
    if (o.file.empty()) t.fail("file", "file must not be empty (leave out [output] to write no file)");
    o.snapshotEvery = t.nonNegative("snapshot_every", "s", 0.0);
    o.seriesEvery = t.nonNegative("series_every", "s", 0.0);
    o.checkpointEvery = t.nonNegative("checkpoint_every", "s", 0.0);
    o.checkpointFile = t.string("checkpoint_file", "");
    if (t.has("checkpoint_file") && o.checkpointFile.empty()) t.fail("checkpoint_file", "checkpoint_file must not be empty");
    if (o.checkpointFile == o.file)
      t.fail("checkpoint_file", "checkpoint_file must differ from file (\"" + o.file + "\")");
    if (t.has("wall_stress")) wallStressTable_ = &t.subTable("wall_stress", "[output.wall_stress]", "wall_stress.").table();
    o.contacts = t.boolean("contacts", false);
    o.renderEvery = t.nonNegative("render_every", "s", 0.0);
    const std::string stem = o.file.size() > 3 && o.file.ends_with(".h5") ? o.file.substr(0, o.file.size() - 3) : o.file;
    o.renderFile = stem + "_frame";
    if (t.has("render")) {
      const TableReader r = t.subTable("render", "[output.render]", "render.");
      o.renderFile = readView(r, o.renderView, false).value_or(o.renderFile);
      if (o.renderEvery == 0.0) t.fail("render", "[output.render] needs [output] render_every > 0 (s between pictures)");
    } else if (o.renderEvery > 0.0) {
      t.fail("render_every", "render_every needs an [output.render] table (the view: camera, color, ...; {} for the defaults)");
    }
  }

  // View options of a render stage or [output.render], and its `file` (required for a stage).
  std::optional<std::string> readView(const TableReader& r, render::ViewOptions& view, bool fileRequired) const {
    std::optional<std::string> file;
    for (const auto& [key, node] : r.table()) {
      const std::string name(key.str());
      if (name == "file") {
        file = r.string("file");
        if (file->empty()) r.fail("file", r.label("file") + " must not be empty");
        continue;
      }
      applyViewOption(view, name, viewText(node), src_.at(node), r.label(name));
    }
    if (fileRequired && !file) r.missing("file", "the PNG file to write");
    return file;
  }

  // A view option's TOML value as the text the command line would give.
  static std::string viewText(const toml::node& node) {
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

  // After the walls: the profile walls are named.
  void parseWallStress() {
    if (!wallStressTable_) return;
    const TableReader t(src_, *wallStressTable_, "[output.wall_stress]", "wall_stress.");
    t.allowOnly({"bins", "z_min", "z_max", "window", "profile_walls"});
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
                                                       " m must be above wall_stress.z_min = " + formatNumber(w.zMin, 6) + " m");
    const double series = scene_.output.seriesEvery;
    w.window = t.nonNegative("window", "s", series);
    if (t.has("window")) {
      if (!(series > 0))
        t.fail("window", "wall_stress.window needs [output] series_every > 0 (the window is a whole number of series "
                         "intervals)");
      const double ratio = w.window / series;
      if (ratio < 0.5 || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio)
        t.fail("window", "wall_stress.window = " + formatNumber(w.window, 6) +
                             " s must be a whole number of series intervals (series_every = " + formatNumber(series, 6) + " s)");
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

  void parseMaterial(const TableReader& t) {
    t.allowOnly({"name", "density", "youngs_modulus", "poisson_ratio"});
    Material m;
    m.where = t.where();
    m.name = t.string("name");
    if (m.name.empty()) t.fail("name", "material name must not be empty");
    for (const auto& other : scene_.materials)
      if (other.name == m.name)
        t.fail("name", "duplicate material name \"" + m.name + "\" (first defined at " + lineOf(other.where) + ")");
    m.density = t.positive("density", "kg/m³");
    m.youngsModulus = t.positive("youngs_modulus", "Pa");
    m.poissonRatio = t.number("poisson_ratio", "");
    if (!(m.poissonRatio > -1.0 && m.poissonRatio < 0.5))
      t.fail("poisson_ratio", "poisson_ratio must be in the open interval (-1, 0.5), got " +
                                  formatNumber(m.poissonRatio, 6));
    scene_.materials.push_back(std::move(m));
    particleUse_.emplace_back();
  }

  std::vector<std::string> materialNames() const {
    std::vector<std::string> names;
    for (const auto& m : scene_.materials) names.push_back(m.name);
    return names;
  }

  int materialIndex(const toml::node& node, const std::string& label) const {
    const std::string name = detail::stringOf(src_, node, label);
    for (std::size_t i = 0; i < scene_.materials.size(); ++i)
      if (scene_.materials[i].name == name) return static_cast<int>(i);
    std::vector<std::string_view> known;
    for (const auto& m : scene_.materials) known.push_back(m.name);
    std::string message = "unknown material \"" + name + "\"";
    const std::string suggestion = detail::closestMatch(name, known);
    if (!suggestion.empty()) message += "; did you mean \"" + suggestion + "\"?";
    message += " (materials defined: " + quotedList(materialNames(), "none; add a [[material]]") + ")";
    src_.fail(src_.at(node), message);
  }

  int materialOf(const TableReader& t, std::string_view key) const {
    return materialIndex(t.require(key, "a material name"), t.label(key));
  }

  void parseContact(const TableReader& t) {
    t.allowOnly({"between", "normal", "normal_damping", "normal_stiffness", "tangential", "tangential_stiffness",
                 "tangential_damping", "friction", "rolling_friction"});
    Contact c;
    c.where = t.where();
    const toml::array& between = t.array("between", "an array of 2 material names");
    if (between.size() != 2)
      t.fail("between", "between must name exactly 2 materials, e.g. [\"glass\", \"steel\"], got " +
                            std::to_string(between.size()));
    c.materialA = materialIndex(between[0], "between[0]");
    c.materialB = materialIndex(between[1], "between[1]");
    if (const Contact* earlier = scene_.contactBetween(c.materialA, c.materialB))
      t.fail("between", "duplicate [[contact]] for \"" + scene_.materials[c.materialA].name + "\" and \"" +
                            scene_.materials[c.materialB].name + "\" (first defined at " + lineOf(earlier->where) +
                            ")");

    const std::string normal = choiceOf(t, "normal", {"hkk", "hertz", "linear"});
    c.normal = normal == "hkk" ? NormalLaw::Hkk : normal == "hertz" ? NormalLaw::Hertz : NormalLaw::Linear;
    c.normalDamping = t.nonNegative("normal_damping", c.normal == NormalLaw::Linear ? "kg/s" : "kg m^-1/2 s^-1", 0.0);
    if (c.normal == NormalLaw::Linear) {
      c.normalStiffness = t.positive("normal_stiffness", "N/m");
    } else if (t.has("normal_stiffness")) {
      src_.fail(t.whereKey("normal_stiffness"),
                "normal_stiffness is only used by normal = \"linear\"; \"" + normal +
                    "\" takes kn = 4/3 E* sqrt(R*) from the materials, so remove normal_stiffness");
    }
    // One scene runs one composition (composition.hpp), so linear cannot sit beside hertz/hkk.
    for (std::size_t i = 0; i < scene_.contacts.size(); ++i) {
      const Contact& other = scene_.contacts[i];
      if (!shareComposition(other.normal, c.normal))
        t.fail("normal", "normal = \"" + normal + "\" cannot be mixed with normal = \"" + normalLawName(other.normal) +
                             "\" (the [[contact]] at " + lineOf(other.where) +
                             "): the engine compiles one normal law family per scene, so use either \"linear\" "
                             "or \"hertz\"/\"hkk\" for all contacts");
    }

    const std::string tangential = choiceOf(t, "tangential", {"none", "cundall"}, "none");
    if (tangential == "cundall") {
      c.tangential = TangentialLaw::Cundall;
      c.tangentialStiffness = t.positive("tangential_stiffness", "N/m");
      c.tangentialDamping = t.nonNegative("tangential_damping", "kg/s", 0.0);
      if (!t.has("friction")) t.missing("friction", "Coulomb coefficient, needed with tangential = \"cundall\"");
      c.friction = t.nonNegative("friction", "", 0.0);
      c.rollingFriction = t.nonNegative("rolling_friction", "", 0.0);
    } else {
      c.tangential = TangentialLaw::None;
      for (const char* key : {"tangential_stiffness", "tangential_damping", "friction", "rolling_friction"})
        if (t.has(key))
          src_.fail(t.whereKey(key), std::string(key) + " needs tangential = \"cundall\"; this contact has "
                                                        "tangential = \"none\" (the default), which has no "
                                                        "tangential force");
    }
    scene_.contacts.push_back(std::move(c));
  }

  void parseWall(const TableReader& t) {
    t.allowOnly({"name", "material", "vertices", "active"});
    Wall w;
    w.where = t.where();
    w.name = t.string("name");
    if (w.name.empty()) t.fail("name", "wall name must not be empty");
    for (const auto& other : scene_.walls)
      if (other.name == w.name)
        t.fail("name", "duplicate wall name \"" + w.name + "\" (first defined at " + lineOf(other.where) + ")");
    w.material = materialOf(t, "material");
    const toml::array& vertices = t.array("vertices", "an array of 3 or 4 vertices [[x, y, z], ...]");
    if (vertices.size() != 3 && vertices.size() != 4)
      t.fail("vertices", "a wall needs 3 or 4 vertices (a triangle or a convex quadrilateral), got " +
                             std::to_string(vertices.size()));
    for (std::size_t i = 0; i < vertices.size(); ++i)
      w.vertices.push_back(detail::vec3Of(src_, vertices[i], "vertices[" + std::to_string(i) + "]", "m"));
    checkWallGeometry(w.vertices, t.whereValue("vertices"));
    w.active = t.boolean("active", true);
    scene_.walls.push_back(std::move(w));
  }

  void checkWallGeometry(const std::vector<Vec3>& v, const SourceLocation& where) const {
    const std::string problem = detail::wallGeometryProblem(v);
    if (!problem.empty()) src_.fail(where, problem);
  }

  // --- stages ------------------------------------------------------------------------------------

  void parseStage(const TableReader& t) {
    static const std::vector<std::string_view> actions = {"create", "source", "remove", "activate", "deactivate", "run",
                                                          "render"};
    t.allowOnly({"create", "source", "remove", "activate", "deactivate", "run", "render"});
    std::vector<std::string_view> present;
    for (auto a : actions)
      if (t.has(a)) present.push_back(a);
    std::sort(present.begin(), present.end(),
              [&](std::string_view a, std::string_view b) { return before(t.whereKey(a), t.whereKey(b)); });
    if (present.empty())
      src_.fail(t.where(),
                "[[stage]] has no action; give exactly one of create, source, remove, activate, deactivate, run, render");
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
  RunAction parseRun(const TableReader& t) const {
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
      src_.fail(src_.at(value), "run must be a time in s or a table { until_settled = J per particle, max_time = s }, got " +
                                    detail::typeName(value));
    run.duration = t.number("run", "s");
    if (!(run.duration > 0))
      t.fail("run", "run must be > 0 s (the simulated time to advance), got " + formatNumber(run.duration, 6));
    return run;
  }

  // radius = 0.002 | { min, max } | { mean, std, min, max } | { sizes, fractions | mass_fractions }.
  RadiusDistribution parseRadiusDistribution(const TableReader& c) const {
    RadiusDistribution d;
    const toml::node& radius =
        c.require("radius", "a number in m, { min, max }, { mean, std, min, max } or { sizes, fractions }");
    const auto* table = radius.as_table();
    if (!table) {
      if (!radius.is_number())
        src_.fail(src_.at(radius), "radius must be a number (m) or a table ({ min, max }, { mean, std, min, max } or "
                                   "{ sizes, fractions }), got " + detail::typeName(radius));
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
        if (!(f >= 0)) src_.fail(src_.at(fractions[i]), "radius." + fractionsKey + "[" + std::to_string(i) + "] must be >= 0");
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
      r.fail("min", "radius.min = " + formatNumber(d.min, 6) + " m is larger than radius.max = " + formatNumber(d.max, 6) + " m");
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

  SourceAction parseSource(const TableReader& c, const SourceLocation& stageWhere) {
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
      const double smallest = 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius.min, 3) * scene_.materials[s.material].density;
      estimate = s.count > 0 ? std::min<double>(estimate, s.mass / smallest) : s.mass / smallest;
    }
    noteParticleMaterial(s.material, stageWhere, std::max(2.0, estimate));
    return s;
  }

  SwitchWallsAction parseSwitch(const TableReader& t, std::string_view action) const {
    SwitchWallsAction s;
    s.activate = action == "activate";
    const toml::array& names = t.array(action, "an array of wall or wall group names");
    if (names.empty()) t.fail(action, std::string(action) + " must name at least one wall");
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
    // A wall named twice, alone and in a group, is switched (or summed) once.
    std::vector<bool> named(scene_.walls.size(), false);
    auto add = [&](int wall) {
      if (!named[wall]) s.walls.push_back(wall);
      named[wall] = true;
    };
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string name =
          detail::stringOf(src_, names[i], std::string(action) + "[" + std::to_string(i) + "]");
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
        src_.fail(src_.at(names[i]), message);
      }
    }
    return s;
  }

  void noteParticleMaterial(int material, const SourceLocation& where, double count) {
    ParticleUse& use = particleUse_[material];
    if (use.count == 0) use.first = where;
    use.count += count;
  }

  CreateAction parseCreate(const TableReader& c, const SourceLocation& stageWhere) {
    c.allowOnly({"particles", "lattice", "random", "radius", "material", "velocity", "velocity_spread", "jitter"});
    std::vector<std::string_view> forms;
    for (std::string_view f : {"particles", "lattice", "random"})
      if (c.has(f)) forms.push_back(f);
    std::sort(forms.begin(), forms.end(),
              [&](std::string_view a, std::string_view b) { return before(c.whereKey(a), c.whereKey(b)); });
    if (forms.empty()) src_.fail(c.where(), "create needs one of particles, lattice or random");
    if (forms.size() > 1)
      src_.fail(c.whereKey(forms[1]), "create has both " + std::string(forms[0]) + " and " + std::string(forms[1]) +
                                          "; use one [[stage]] for each");
    CreateAction out;
    if (forms[0] == "particles") {
      const TableReader form(src_, c.table(), "create (particles form)");
      form.allowOnly({"particles"});
      out.what = parseParticleList(c, stageWhere);
    } else if (forms[0] == "lattice") {
      const TableReader form(src_, c.table(), "create (lattice form)");
      form.allowOnly({"lattice", "radius", "material", "velocity", "velocity_spread", "jitter"});
      out.what = parseLattice(form, stageWhere);
    } else {
      const TableReader form(src_, c.table(), "create (random form)");
      form.allowOnly({"random", "radius", "material", "velocity"});
      out.what = parseRandom(form, stageWhere);
    }
    return out;
  }

  std::vector<ParticleInit> parseParticleList(const TableReader& c, const SourceLocation& stageWhere) {
    const toml::array& list = c.array("particles", "an array of particle tables [{ position, radius, material }, ...]");
    if (list.empty()) c.fail("particles", "particles must list at least one particle");
    std::vector<ParticleInit> particles;
    particles.reserve(list.size());
    std::vector<SourceLocation> positionWhere;
    const Box& domain = scene_.simulation.domain;
    for (const auto& e : list) {
      const auto* table = e.as_table();
      if (!table)
        src_.fail(src_.at(e), "each particle must be a table { position, radius, material, ... }, got " +
                                  detail::typeName(e));
      const TableReader t(src_, *table, "particle");
      t.allowOnly({"position", "velocity", "angular_velocity", "radius", "material"});
      ParticleInit p;
      p.where = t.where();
      p.position = t.vec3("position", "m");
      if (!domain.contains(p.position))
        t.fail("position", "particle centre " + formatVec(p.position) + " m is outside the domain " + domainText());
      p.velocity = t.vec3("velocity", "m/s", Vec3::Zero());
      p.angularVelocity = t.vec3("angular_velocity", "rad/s", Vec3::Zero());
      p.radius = t.positive("radius", "m");
      p.material = materialOf(t, "material");
      noteParticleMaterial(p.material, stageWhere, 1);
      particles.push_back(std::move(p));
      positionWhere.push_back(t.whereValue("position"));
    }
    if (const auto o = firstListOverlap(particles)) {
      const ParticleInit& a = particles[o->later];
      const ParticleInit& b = particles[o->earlier];
      const double reach = a.radius + b.radius;
      const std::string earlierWhere = b.where.line != a.where.line ? " (" + lineOf(b.where) + ")" : "";
      src_.fail(positionWhere[o->later],
                "particles[" + std::to_string(o->later) + "] overlaps particles[" + std::to_string(o->earlier) + "]" +
                    earlierWhere + ": centres " + formatVec(a.position) + " m and " + formatVec(b.position) + " m are " +
                    formatNumber(o->distance, 6) + " m apart, less than the sum of their radii " +
                    formatNumber(reach, 6) + " m (overlap " + formatNumber(reach - o->distance) +
                    " m); particles may touch but not overlap: place their centres at least the sum of their radii "
                    "apart, or make them smaller");
    }
    return particles;
  }

  // The first particle of a list, in list order, whose sphere overlaps an earlier one's, and the earliest
  // such one. The particles are binned in cells at least a largest diameter wide, so each meets only its
  // neighbours. Touching, to within rounding (1e-9 of the radii), is not overlapping.
  struct ListOverlap {
    std::size_t later = 0, earlier = 0;
    double distance = 0.0;
  };
  static std::optional<ListOverlap> firstListOverlap(const std::vector<ParticleInit>& ps) {
    double largest = 0.0;
    Vec3 low = ps.front().position, high = low;
    for (const auto& p : ps) {
      largest = std::max(largest, p.radius);
      low = low.cwiseMin(p.position);
      high = high.cwiseMax(p.position);
    }
    // At most 2^20 cells along an axis, so that a cell's coordinates pack into one key.
    constexpr std::int64_t last = (std::int64_t{1} << 20) - 1;
    const double edge = std::max(2.0 * largest, (high - low).maxCoeff() / static_cast<double>(last));
    auto cellOf = [&](const Vec3& x) {
      std::array<std::int64_t, 3> c{};
      for (int k = 0; k < 3; ++k) {
        const double u = (x[k] - low[k]) / edge;
        c[k] = u < static_cast<double>(last) ? static_cast<std::int64_t>(u) : last;  // and NaN (inf / inf)
      }
      return c;
    };
    auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
      return static_cast<std::uint64_t>(x) | static_cast<std::uint64_t>(y) << 20 | static_cast<std::uint64_t>(z) << 40;
    };
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const auto c = cellOf(ps[i].position);
      std::optional<ListOverlap> found;
      for (std::int64_t z = c[2] - 1; z <= c[2] + 1; ++z)
        for (std::int64_t y = c[1] - 1; y <= c[1] + 1; ++y)
          for (std::int64_t x = c[0] - 1; x <= c[0] + 1; ++x) {
            if (x < 0 || y < 0 || z < 0 || x > last || y > last || z > last) continue;
            const auto cell = cells.find(key(x, y, z));
            if (cell == cells.end()) continue;
            for (const std::size_t j : cell->second) {
              const double reach = ps[i].radius + ps[j].radius;
              const double distance = (ps[i].position - ps[j].position).norm();
              if (reach - distance > 1e-9 * reach && (!found || j < found->earlier)) found = ListOverlap{i, j, distance};
            }
          }
      if (found) return found;
      cells[key(c[0], c[1], c[2])].push_back(i);
    }
    return std::nullopt;
  }

  LatticeFill parseLattice(const TableReader& c, const SourceLocation& stageWhere) {
    LatticeFill f;
    f.where = c.where();
    const TableReader box = c.subTable("lattice", "lattice", "lattice.");
    box.allowOnly({"min", "max", "spacing"});
    f.box = readBox(box);
    requireInsideDomain(f.box, c.whereValue("lattice"), "the lattice box");
    f.spacing = box.positive("spacing", "m");
    // Sites as the engine places them (lattice.hpp): one per whole spacing along each axis.
    const auto sites = latticeCounts(f);
    for (int i = 0; i < 3; ++i)
      if (sites[i] == 0)
        box.fail("spacing", "the lattice has no sites: the box is " + formatNumber(f.box.max[i] - f.box.min[i]) +
                                " m wide along " + kAxis[i] + ", less than one spacing " + formatNumber(f.spacing) +
                                " m (sites are at min + (i + 1/2) spacing, one per whole spacing)");
    f.radius = c.positive("radius", "m");
    f.material = materialOf(c, "material");
    f.velocity = c.vec3("velocity", "m/s", Vec3::Zero());
    f.velocitySpread = c.nonNegative("velocity_spread", "m/s", 0.0);
    f.jitter = c.nonNegative("jitter", "m", 0.0);
    // Neighbouring sites can close in by 2 × jitter (each coordinate moves by up to jitter); they must
    // still not overlap. A lattice of one site has no neighbours.
    const int along = sites[0] > 1 ? 0 : sites[1] > 1 ? 1 : sites[2] > 1 ? 2 : -1;
    if (along >= 0 && 2 * (f.radius + f.jitter) > f.spacing) {
      // Sites are numbered along x first, then y, then z: site 1 is site 0's neighbour along `along`.
      const Vec3 first = latticeSite(f, 0, 0, 0);
      const Vec3 second = latticeSite(f, along == 0, along == 1, along == 2);
      const bool jitter = f.jitter > 0;
      c.fail(c.has("jitter") ? "jitter" : "radius",
             "lattice particles would overlap: 2 × (radius + jitter) = " + formatNumber(2 * (f.radius + f.jitter)) +
                 " m exceeds lattice.spacing = " + formatNumber(f.spacing) + " m: neighbouring sites 0 at " +
                 formatVec(first) + " m and 1 at " + formatVec(second) + " m are " +
                 formatNumber(f.spacing) + " m apart, so their particles " + (jitter ? "can overlap by up to " : "overlap by ") +
                 formatNumber(2 * (f.radius + f.jitter) - f.spacing) + " m" + (jitter ? " after jitter" : "") +
                 "; particles may touch but not overlap: use lattice.spacing >= 2 × (radius + jitter)" +
                 (jitter ? ", or a smaller radius or jitter" : ", or a smaller radius"));
    }
    noteParticleMaterial(f.material, stageWhere,
                         static_cast<double>(sites[0]) * static_cast<double>(sites[1]) * static_cast<double>(sites[2]));
    return f;
  }

  RandomFill parseRandom(const TableReader& c, const SourceLocation& stageWhere) {
    RandomFill f;
    f.where = c.where();
    const TableReader box = c.subTable("random", "random", "random.");
    box.allowOnly({"min", "max", "count"});
    f.box = readBox(box);
    requireInsideDomain(f.box, c.whereValue("random"), "the random box");
    f.count = box.integer("count");
    if (f.count <= 0) box.fail("count", "random.count must be > 0, got " + std::to_string(f.count));
    // The random fill draws its radius uniformly: the fixed and { min, max } forms of a source's radius.
    if (const auto* range = c.find("radius"); range && range->as_table())
      TableReader(src_, *range->as_table(), "radius", "radius.").allowOnly({"min", "max"});
    const RadiusDistribution radius = parseRadiusDistribution(c);
    f.radiusMin = radius.min;
    f.radiusMax = radius.max;
    f.material = materialOf(c, "material");
    f.velocity = c.vec3("velocity", "m/s", Vec3::Zero());
    noteParticleMaterial(f.material, stageWhere, static_cast<double>(f.count));
    return f;
  }

  // --- whole-scene checks ------------------------------------------------------------------------

  // Every pair of materials whose particles can touch needs a [[contact]]: two particle materials, a
  // material with itself when it has two or more particles, a particle material with a wall's.
  void checkContactCoverage() const {
    const auto& mats = scene_.materials;
    // Particle pairs, reported at the create stage that first makes the pair possible.
    for (std::size_t a = 0; a < mats.size(); ++a) {
      if (particleUse_[a].count == 0) continue;
      for (std::size_t b = 0; b <= a; ++b) {
        if (particleUse_[b].count == 0 || (a == b && particleUse_[a].count < 2)) continue;
        if (scene_.contactBetween(static_cast<int>(a), static_cast<int>(b))) continue;
        const bool aLater = !before(particleUse_[a].first, particleUse_[b].first);
        const std::size_t later = aLater ? a : b, earlier = aLater ? b : a;
        std::string message = "no [[contact]] between \"" + mats[later].name + "\" and \"" + mats[earlier].name +
                              "\": \"" + mats[later].name + "\" particles created here can touch ";
        message += a == b ? "each other" : "\"" + mats[earlier].name + "\" particles (created at " +
                                               lineOf(particleUse_[earlier].first) + ")";
        message += "; add a [[contact]] with between = [\"" + mats[later].name + "\", \"" + mats[earlier].name + "\"]";
        src_.fail(particleUse_[later].first, message);
      }
    }
    for (std::size_t a = 0; a < mats.size(); ++a) {
      if (particleUse_[a].count == 0) continue;
      for (const auto& w : scene_.walls) {
        if (scene_.contactBetween(static_cast<int>(a), w.material)) continue;
        const std::string& wm = mats[w.material].name;
        src_.fail(particleUse_[a].first, "no [[contact]] between \"" + mats[a].name + "\" and \"" + wm + "\": \"" +
                                             mats[a].name + "\" particles created here can touch wall \"" + w.name +
                                             "\" (material \"" + wm + "\", " + lineOf(w.where) +
                                             "); add a [[contact]] with between = [\"" + mats[a].name + "\", \"" +
                                             wm + "\"]");
      }
    }
  }

  void checkTimeStep() {
    const TimeStepEstimate est = estimateTimeStep(scene_);
    const double dt = scene_.simulation.dt;
    // The limit is one contact's; a sphere with several contacts in line is stiffer (three spheres
    // between two walls turn unstable at 0.77 of it: tests/stability), so a step close to it is warned of.
    constexpr double severalContacts = 0.7;
    if (dt > severalContacts * est.stabilityLimit && !(dt > est.stabilityLimit)) {
      const SourceLocation& w = dtWhere_;
      const std::string where =
          w.line == 0 ? w.file : w.file + ":" + std::to_string(w.line) + ":" + std::to_string(w.column);
      scene_.warnings.push_back(where + ": warning: dt = " + formatNumber(dt, 6) + " s is above " +
                                formatNumber(severalContacts, 2) + " of the stability limit of one contact (" +
                                formatNumberDown(est.stabilityLimit) + " s); a sphere with several contacts in a "
                                "row is unstable near there (three between two walls at 0.77 of it): for dense "
                                "packings use dt <= " + formatNumberDown(severalContacts * est.stabilityLimit) + " s");
    }
    if (!(dt > est.stabilityLimit)) return;
    // Rounded down: a dt that passes the printed bound passes the check.
    const std::string limit = formatNumberDown(est.stabilityLimit);
    std::string message = "dt = " + formatNumber(dt, 6) + " s is above the stability limit " + limit + " s (" +
                          est.limitingContact + "); use dt <= " + limit + " s";
    if (std::isfinite(est.contactTime))
      message += " (common practice: dt <= t_c/50 = " + formatNumberDown(est.contactTime / 50) + " s)";
    src_.fail(dtWhere_, message);
  }

  Source src_;
  TableReader root_;
  Scene scene_;
  SourceLocation dtWhere_;
  const toml::table* wallStressTable_ = nullptr;
  // Per material: how many particles of it the stages create, and where the first are created.
  struct ParticleUse {
    double count = 0;
    SourceLocation first;
  };
  std::vector<ParticleUse> particleUse_;
};

}  // namespace

namespace {

// One --set: walks the dotted path (a [[table]] array by index or by its element's `name`), creating
// missing tables, and puts the value (TOML; a bare word is taken as a string) at its end.
void applyOverride(toml::table& root, const std::string& spec) {
  const std::string where = "--set " + spec;
  auto fail = [&](const std::string& message) { throw InputError(SourceLocation{where, 0, 0}, message); };
  const auto equals = spec.find('=');
  if (equals == std::string::npos || equals == 0)
    fail("expected KEY=VALUE, e.g. simulation.dt=1e-6 or material[beads].youngs_modulus=5e5");
  const std::string path = spec.substr(0, equals), text = spec.substr(equals + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text, std::string_view(where));
  } catch (const toml::parse_error&) {  // a bare word: the string, quoted as TOML quotes it
    std::ostringstream quoted;
    quoted << toml::table{{"v", text}};
    parsed = toml::parse(quoted.str(), std::string_view(where));
  }
  toml::table* table = &root;
  std::size_t begin = 0;
  while (true) {
    const std::size_t dot = path.find('.', begin);
    std::string segment = path.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
    std::optional<std::string> select;
    if (const auto open = segment.find('['); open != std::string::npos) {
      if (segment.back() != ']') fail("'" + segment + "' must look like name[index] or name[element name]");
      select = segment.substr(open + 1, segment.size() - open - 2);
      segment.resize(open);
    }
    if (segment.empty()) fail("an empty key in '" + path + "'");
    const bool last = dot == std::string::npos;
    if (last && !select) {
      parsed.get("v")->visit([&](auto&& node) { table->insert_or_assign(segment, std::move(node)); });
      return;
    }
    if (select) {
      toml::array* array = table->get_as<toml::array>(segment);
      if (!array || !array->is_array_of_tables()) fail("the scene has no [[" + segment + "]] tables");
      toml::table* chosen = nullptr;
      std::string names;
      const bool byIndex = !select->empty() && select->find_first_not_of("0123456789") == std::string::npos;
      for (std::size_t k = 0; k < array->size(); ++k) {
        toml::table* element = array->get(k)->as_table();
        const auto name = element->get_as<std::string>("name");
        if (name) names += (names.empty() ? "" : ", ") + name->get();
        if (byIndex ? k == std::stoul(*select) : (name && name->get() == *select)) chosen = element;
      }
      if (!chosen)
        fail(byIndex ? "[[" + segment + "]] has " + std::to_string(array->size()) + " tables (0 to " +
                           std::to_string(array->size() - 1) + "), not " + *select
                     : "no [[" + segment + "]] is named '" + *select + "'" + (names.empty() ? "" : " (the names: " + names + ")"));
      if (last) fail("'" + path + "' names a whole [[" + segment + "]] table; name one of its keys after a dot");
      table = chosen;
    } else {
      toml::node* next = table->get(segment);
      if (!next) next = table->insert_or_assign(segment, toml::table{}).first->second.as_table();
      if (!next->is_table()) fail("'" + segment + "' in '" + path + "' is a value, not a table");
      table = next->as_table();
    }
    begin = dot + 1;
  }
}

}  // namespace

Scene parseSceneText(const std::string& text, const std::string& path, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(path));
  } catch (const toml::parse_error& e) {
    SourceLocation where{path, static_cast<int>(e.source().begin.line), static_cast<int>(e.source().begin.column)};
    throw InputError(where, "TOML syntax error: " + std::string(e.description()));
  }
  for (const auto& spec : overrides) applyOverride(root, spec);
  Scene scene = SceneParser(root, path).parse();
  scene.text = text;
  // A checkpoint recognises its scene by this text: the overrides are part of it.
  for (const auto& spec : overrides) scene.text += "\n# --set " + spec;
  return scene;
}

Scene parseSceneFile(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(SourceLocation{path, 0, 0}, std::string("cannot open the scene file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(SourceLocation{path, 0, 0}, "cannot read the scene file");
  return parseSceneText(text.str(), path, overrides);
}

}  // namespace silodem::scene
