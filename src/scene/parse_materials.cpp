// [[material]] and [[contact]], and material names as the other tables give them.
#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "silodem/scene/composition.hpp"
#include "scene_parser.hpp"

namespace silodem::scene::detail {

namespace {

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

}  // namespace

void SceneParser::parseMaterial(const TableReader& t) {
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
    t.fail("poisson_ratio",
           "poisson_ratio must be in the open interval (-1, 0.5), got " + formatNumber(m.poissonRatio, 6));
  scene_.materials.push_back(std::move(m));
  particleUse_.emplace_back();
}

std::vector<std::string> SceneParser::materialNames() const {
  std::vector<std::string> names;
  for (const auto& m : scene_.materials) names.push_back(m.name);
  return names;
}

int SceneParser::materialIndex(const toml::node& node, const std::string& label) const {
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

int SceneParser::materialOf(const TableReader& t, std::string_view key) const {
  return materialIndex(t.require(key, "a material name"), t.label(key));
}

void SceneParser::parseContact(const TableReader& t) {
  t.allowOnly({"between", "normal", "normal_damping", "normal_stiffness", "tangential", "tangential_stiffness",
               "tangential_damping", "friction", "rolling_friction", "rolling_model", "rolling_damping"});
  Contact c;
  c.where = t.where();
  const toml::array& between = t.array("between", "an array of 2 material names");
  if (between.size() != 2)
    t.fail("between",
           "between must name exactly 2 materials, e.g. [\"glass\", \"steel\"], got " + std::to_string(between.size()));
  c.materialA = materialIndex(between[0], "between[0]");
  c.materialB = materialIndex(between[1], "between[1]");
  if (const Contact* earlier = scene_.contactBetween(c.materialA, c.materialB))
    t.fail("between", "duplicate [[contact]] for \"" + scene_.materials[c.materialA].name + "\" and \"" +
                          scene_.materials[c.materialB].name + "\" (first defined at " + lineOf(earlier->where) + ")");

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
    const std::string model = choiceOf(t, "rolling_model", {"spin", "epsd"}, "spin");
    c.rollingModel = model == "epsd" ? RollingModel::Epsd : RollingModel::Spin;
    if (t.has("rolling_model") && !(c.rollingFriction > 0.0))
      src_.fail(t.whereKey("rolling_model"), "rolling_model needs rolling_friction > 0 in the same [[contact]]");
    if (c.rollingModel == RollingModel::Epsd) {
      c.rollingDamping = t.nonNegative("rolling_damping", "", 0.3);
    } else if (t.has("rolling_damping")) {
      src_.fail(t.whereKey("rolling_damping"), "rolling_damping is the dashpot of rolling_model = \"epsd\"; this "
                                               "contact's rolling model is \"spin\", which has none");
    }
    // One scene runs one composition: one rolling model for every contact that rolls.
    for (const Contact& other : scene_.contacts)
      if (c.rollingFriction > 0.0 && other.rollingFriction > 0.0 && !shareComposition(other.rollingModel, c.rollingModel))
        t.fail("rolling_model", "rolling_model = \"" + model + "\" cannot be mixed with rolling_model = \"" +
                                    rollingModelName(other.rollingModel) + "\" (the [[contact]] at " + lineOf(other.where) +
                                    "): the engine compiles one rolling model per scene");
  } else {
    c.tangential = TangentialLaw::None;
    for (const char* key :
         {"tangential_stiffness", "tangential_damping", "friction", "rolling_friction", "rolling_model", "rolling_damping"})
      if (t.has(key))
        src_.fail(t.whereKey(key), std::string(key) +
                                       " needs tangential = \"cundall\"; this contact has "
                                       "tangential = \"none\" (the default), which has no "
                                       "tangential force");
  }
  scene_.contacts.push_back(std::move(c));
}

}  // namespace silodem::scene::detail
