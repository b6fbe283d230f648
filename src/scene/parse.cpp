#include "silodem/scene/parse.hpp"
// The scene parser's entry points, the order in which it reads the tables, and the checks of the whole
// scene; the tables are read in parse_*.cpp (scene_parser.hpp).

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

#include "silodem/scene/timestep.hpp"
#include "scene_parser.hpp"
#include "toml_reader.hpp"

namespace silodem::scene {
namespace detail {

SceneParser::SceneParser(const toml::table& root, const std::string& path)
    : src_(path), root_(src_, root, "the scene file") {
  scene_.path = path;
}

Scene SceneParser::parse() {
  root_.allowOnly({"simulation", "output", "material", "contact", "wall", "silo", "mesh", "motion", "sensor", "stage"});
  if (!root_.has("simulation")) src_.fail(rootWhere(), "the scene has no [simulation] table (it sets dt and domain)");
  parseSimulation(root_.subTable("simulation", "[simulation]", ""));
  if (root_.has("output")) parseOutput(root_.subTable("output", "[output]", ""));
  for (const auto* t : tableArray("material")) parseMaterial(TableReader(src_, *t, "[[material]]"));
  for (const auto* t : tableArray("contact")) parseContact(TableReader(src_, *t, "[[contact]]"));
  for (const auto* t : tableArray("wall")) parseWall(TableReader(src_, *t, "[[wall]]"));
  parseGeneratedWalls();
  parseWallStress();
  for (const auto* t : tableArray("motion")) parseMotion(TableReader(src_, *t, "[[motion]]"));
  for (const auto* t : tableArray("sensor")) parseSensor(TableReader(src_, *t, "[[sensor]]"));
  for (const auto* t : tableArray("stage")) parseStage(TableReader(src_, *t, "[[stage]]"));
  checkMotions();
  checkContactCoverage();
  // Last, so that every other problem is reported first with its own location.
  checkTimeStep();
  return std::move(scene_);
}

SourceLocation SceneParser::rootWhere() const {
  SourceLocation w = root_.where();
  if (w.line == 0) w.line = w.column = 1;
  return w;
}

// [[name]] (or name = [ {...}, ... ]): an array whose elements are all tables.
std::vector<const toml::table*> SceneParser::tableArray(std::string_view key) const {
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

Box SceneParser::readBox(const TableReader& t) const {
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

std::string SceneParser::domainText() const {
  return formatVec(scene_.simulation.domain.min) + " to " + formatVec(scene_.simulation.domain.max);
}

void SceneParser::requireInsideDomain(const Box& b, const SourceLocation& where, const std::string& what) const {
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

// --- whole-scene checks ------------------------------------------------------------------------

// A create or source stage makes `count` particles of `material` (for checkContactCoverage).
void SceneParser::noteParticleMaterial(int material, const SourceLocation& where, double count) {
  ParticleUse& use = particleUse_[material];
  if (use.count == 0) use.first = where;
  use.count += count;
}

// Every pair of materials whose particles can touch needs a [[contact]]: two particle materials, a
// material with itself when it has two or more particles, a particle material with a wall's.
void SceneParser::checkContactCoverage() const {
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
      message +=
          a == b ? "each other"
                 : "\"" + mats[earlier].name + "\" particles (created at " + lineOf(particleUse_[earlier].first) + ")";
      message += "; add a [[contact]] with between = [\"" + mats[later].name + "\", \"" + mats[earlier].name + "\"]";
      src_.fail(particleUse_[later].first, message);
    }
  }
  for (std::size_t a = 0; a < mats.size(); ++a) {
    if (particleUse_[a].count == 0) continue;
    for (const auto& w : scene_.walls) {
      if (scene_.contactBetween(static_cast<int>(a), w.material)) continue;
      const std::string& wm = mats[w.material].name;
      src_.fail(particleUse_[a].first,
                "no [[contact]] between \"" + mats[a].name + "\" and \"" + wm + "\": \"" + mats[a].name +
                    "\" particles created here can touch wall \"" + w.name + "\" (material \"" + wm + "\", " +
                    lineOf(w.where) + "); add a [[contact]] with between = [\"" + mats[a].name + "\", \"" + wm + "\"]");
    }
  }
}

void SceneParser::checkTimeStep() {
  const TimeStepEstimate est = estimateTimeStep(scene_);
  const double dt = scene_.simulation.dt;
  // Between the dense-packing bound and the one-contact limit: stable for a sphere with one contact,
  // not for one moving against several at once in a dense bed (timestep.hpp).
  if (dt > est.denseLimit && !(dt > est.stabilityLimit)) {
    const SourceLocation& w = dtWhere_;
    const std::string where =
        w.line == 0 ? w.file : w.file + ":" + std::to_string(w.line) + ":" + std::to_string(w.column);
    scene_.warnings.push_back(where + ": warning: dt = " + formatNumber(dt, 6) +
                              " s is within the stability limit of one contact (" +
                              formatNumberDown(est.stabilityLimit) + " s) but above the bound for " +
                              est.denseLimitingContact + ", " + formatNumberDown(est.denseLimit) +
                              " s: spheres in a dense bed can turn unstable; for beds use dt <= " +
                              formatNumberDown(est.denseLimit) + " s");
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

}  // namespace detail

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
                     : "no [[" + segment + "]] is named '" + *select + "'" +
                           (names.empty() ? "" : " (the names: " + names + ")"));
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
  Scene scene = detail::SceneParser(root, path).parse();
  scene.text = text;
  // A checkpoint recognises its scene by this text: the overrides are part of it.
  for (const auto& spec : overrides) scene.text += "\n# --set " + spec;
  return scene;
}

Scene parseSceneFile(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(SourceLocation{path, 0, 0}, std::string("cannot open the scene file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(SourceLocation{path, 0, 0}, "cannot read the scene file");
  return parseSceneText(text.str(), path, overrides);
}

}  // namespace silodem::scene
