// [[motion]]: walls moved by a prescribed translation, oscillation or rotation, or by a force servo; and
// the move stage that starts a motion waiting for it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "scene_parser.hpp"
#include "silodem/scene/particle_kinds.hpp"

namespace silodem::scene::detail {

namespace {

constexpr double kForever = std::numeric_limits<double>::infinity();
// A wall may move at most this fraction of the smallest radius per step: it must not jump past a sphere
// (walls act on one side only), and the overlap it makes must be resolved like an impact's.
constexpr double kWallStepPerRadius = 0.1;

double polygonArea(const std::vector<Vec3>& v) {
  Vec3 n = Vec3::Zero();
  for (std::size_t k = 0; k < v.size(); ++k) n += v[k].cross(v[(k + 1) % v.size()]);
  return 0.5 * n.norm();
}

// A constant (number or [x, y, z]) or { time = [...], value = [...] }, time from the motion's start.
template <class T, class ReadOne>
TimeTable<T> readTimeTable(const Source& src, const TableReader& t, std::string_view key, std::string_view what,
                           ReadOne readOne) {
  const toml::node& node = t.require(key, what);
  const auto* table = node.as_table();
  if (!table) return TimeTable<T>::constant(readOne(node, t.label(key)));
  const TableReader r(src, *table, t.label(key), t.label(key) + ".");
  r.allowOnly({"time", "value"});
  const toml::array& times = r.array("time", "an array of times in s from the motion's start, increasing");
  const toml::array& values = r.array("value", "an array of values, one per time");
  if (times.size() < 2) r.fail("time", r.label("time") + " needs at least 2 rows, got " + std::to_string(times.size()));
  if (values.size() != times.size())
    r.fail("value", r.label("value") + " has " + std::to_string(values.size()) + " rows, " + r.label("time") + " has " +
                        std::to_string(times.size()) + "; give one value per time");
  TimeTable<T> out;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const std::string label = r.label("time") + "[" + std::to_string(i) + "]";
    const double time = numberOf(src, times[i], label, "s");
    if (i == 0 && time < 0.0)
      src.fail(src.at(times[i]), label + " = " + formatNumber(time, 6) + " s is negative; times count from the motion's start");
    if (i > 0 && !(time > out.time.back()))
      src.fail(src.at(times[i]), r.label("time") + " must increase: " + label + " = " + formatNumber(time, 6) +
                                     " s is not after the row before it (" + formatNumber(out.time.back(), 6) + " s)");
    out.time.push_back(time);
    out.value.push_back(readOne(values[i], r.label("value") + "[" + std::to_string(i) + "]"));
  }
  return out;
}

}  // namespace

void SceneParser::parseMotion(const TableReader& t) {
  t.allowOnly({"name", "walls", "velocity", "oscillation", "rotation", "servo", "start", "stop", "duration"});
  WallMotion m;
  m.where = t.where();
  m.name = t.string("name", "");
  for (const auto& other : scene_.motions)
    if (!m.name.empty() && other.name == m.name)
      t.fail("name", "duplicate motion name \"" + m.name + "\" (first defined at " + lineOf(other.where) + ")");
  m.walls = wallsNamed(t, "walls");

  static constexpr std::string_view kinds[] = {"velocity", "oscillation", "rotation", "servo"};
  std::vector<std::string_view> present;
  for (auto k : kinds)
    if (t.has(k)) present.push_back(k);
  if (present.empty())
    src_.fail(t.where(), "[[motion]] says not how its walls move; give one of velocity, oscillation, rotation, servo");
  if (present.size() > 1)
    t.fail(present[1], "[[motion]] has both '" + std::string(present[0]) + "' and '" + std::string(present[1]) +
                           "'; a motion is one of velocity, oscillation, rotation, servo (give each its own [[motion]], "
                           "one after the other)");
  const std::string_view kind = present[0];
  auto readVec = [&](const toml::node& n, const std::string& label) { return vec3Of(src_, n, label, "m/s"); };
  auto unitOf = [&](const TableReader& r, std::string_view key, std::string_view unit) {
    const Vec3 v = r.vec3(key, unit);
    if (!(v.norm() > 0.0)) r.fail(key, r.label(key) + " must not be zero: it gives a direction");
    return Vec3(v.normalized());
  };

  if (kind == "velocity") {
    m.kind = WallMotion::Kind::Translation;
    m.velocity = readTimeTable<Vec3>(src_, t, "velocity", "[vx, vy, vz] in m/s, or { time, value }", readVec);
    for (const auto& v : m.velocity.value) m.fastestPoint = std::max(m.fastestPoint, v.norm());
  } else if (kind == "oscillation") {
    m.kind = WallMotion::Kind::Oscillation;
    const TableReader r = t.subTable("oscillation", "oscillation", "oscillation.");
    r.allowOnly({"amplitude", "frequency", "phase"});
    m.amplitude = r.vec3("amplitude", "m");
    if (!(m.amplitude.norm() > 0.0)) r.fail("amplitude", "oscillation.amplitude must not be zero");
    m.frequency = r.positive("frequency", "Hz");
    m.phase = r.number("phase", "degrees", 0.0) * std::numbers::pi / 180.0;
    m.fastestPoint = m.amplitude.norm() * 2.0 * std::numbers::pi * m.frequency;
  } else if (kind == "rotation") {
    m.kind = WallMotion::Kind::Rotation;
    const TableReader r = t.subTable("rotation", "rotation", "rotation.");
    r.allowOnly({"axis", "point", "angular_velocity"});
    m.axis = unitOf(r, "axis", "");
    m.point = r.vec3("point", "m");
    m.angularVelocity = readTimeTable<double>(src_, r, "angular_velocity", "rad/s, or { time, value }",
                                              [&](const toml::node& n, const std::string& label) {
                                                return numberOf(src_, n, label, "rad/s");
                                              });
    double reach = 0.0;  // the farthest vertex from the axis
    for (int w : m.walls)
      for (const auto& v : scene_.walls[w].vertices) {
        const Vec3 d = v - m.point;
        reach = std::max(reach, (d - d.dot(m.axis) * m.axis).norm());
      }
    for (double omega : m.angularVelocity.value) m.fastestPoint = std::max(m.fastestPoint, std::abs(omega) * reach);
  } else {
    m.kind = WallMotion::Kind::Servo;
    const TableReader r = t.subTable("servo", "servo", "servo.");
    r.allowOnly({"direction", "force", "pressure", "gain", "max_speed"});
    m.direction = unitOf(r, "direction", "");
    if (r.has("force") == r.has("pressure"))
      src_.fail(r.has("force") ? r.whereKey("pressure") : r.where(),
                "servo needs one target: force (N) or pressure (Pa, times the walls' area)");
    const std::string_view target = r.has("force") ? "force" : "pressure";
    double scale = 1.0;
    if (target == "pressure") {
      scale = 0.0;
      for (int w : m.walls) scale += polygonArea(scene_.walls[w].vertices);
    }
    m.targetForce = readTimeTable<double>(src_, r, target, target == "force" ? "N, or { time, value }" : "Pa, or { time, value }",
                                          [&](const toml::node& n, const std::string& label) {
                                            const double v = numberOf(src_, n, label, target == "force" ? "N" : "Pa");
                                            if (v < 0.0)
                                              src_.fail(src_.at(n), label + " = " + formatNumber(v, 6) +
                                                                        " is negative: the particles can only press");
                                            return v * scale;
                                          });
    m.gain = r.positive("gain", "m/s per N");
    m.maxSpeed = r.positive("max_speed", "m/s");
    m.fastestPoint = m.maxSpeed;
  }

  m.start = t.nonNegative("start", "s", 0.0);
  if (t.has("stop") && t.has("duration"))
    t.fail("duration", "[[motion]] has both stop and duration; give one (stop = start + duration)");
  m.duration = kForever;
  if (t.has("duration")) m.duration = t.positive("duration", "s");
  if (t.has("stop")) {
    const double stop = t.positive("stop", "s");
    if (!(stop > m.start))
      t.fail("stop", "stop = " + formatNumber(stop, 6) + " s must be after start = " + formatNumber(m.start, 6) + " s");
    m.duration = stop - m.start;
  }
  scene_.motions.push_back(std::move(m));
  motionStarted_.push_back(false);
}

// move = ["lower_floor", ...]: starts motions at the stage's time.
MoveAction SceneParser::parseMove(const TableReader& t) {
  MoveAction move;
  const toml::array& names = t.array("move", "an array of [[motion]] names");
  if (names.empty()) t.fail("move", "move must name at least one [[motion]]");
  std::vector<std::string_view> known;
  for (const auto& m : scene_.motions)
    if (!m.name.empty()) known.push_back(m.name);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string name = stringOf(src_, names[i], "move[" + std::to_string(i) + "]");
    const auto it = std::find_if(scene_.motions.begin(), scene_.motions.end(),
                                 [&](const WallMotion& m) { return m.name == name; });
    if (it == scene_.motions.end()) {
      std::string message = "unknown motion \"" + name + "\"";
      const std::string suggestion = closestMatch(name, known);
      if (!suggestion.empty()) message += "; did you mean \"" + suggestion + "\"?";
      std::vector<std::string> shown(known.begin(), known.end());
      src_.fail(src_.at(names[i]), message + " (named [[motion]]s: " + quotedList(shown, "none") + ")");
    }
    const auto index = static_cast<std::size_t>(it - scene_.motions.begin());
    if (motionStarted_[index])
      src_.fail(src_.at(names[i]), "motion \"" + name + "\" is started by an earlier move stage; a motion runs once "
                                   "(define another [[motion]] to move the walls again)");
    if (scene_.motions[index].start > 0.0)
      src_.fail(src_.at(names[i]), "motion \"" + name + "\" has start = " + formatNumber(scene_.motions[index].start, 6) +
                                       " s (" + lineOf(scene_.motions[index].where) +
                                       "); a motion a stage starts has no start time (drop one of them)");
    motionStarted_[index] = true;
    scene_.motions[index].startedByStage = true;
    move.motions.push_back(static_cast<int>(index));
  }
  return move;
}

// A servo's own speed enters the damping force of its walls' contacts, c v: with gain × c >= 1 the
// load overshoots every step and the speed flips sign (chatter). c at its largest: one contact carrying
// the servo's whole target (hkk: γn √ξ at that overlap; linear: γn; hertz: none).
void SceneParser::warnOfServoChatter() {
  for (const auto& m : scene_.motions) {
    if (m.kind != WallMotion::Kind::Servo) continue;
    double load = 0.0;
    for (double f : m.targetForce.value) load = std::max(load, f);
    double damping = 0.0;
    forEachParticleKind(scene_, [&](const ParticleKind& kind) {
      for (int w : m.walls) {
        const Contact* c = scene_.contactBetween(kind.material, scene_.walls[w].material);
        if (!c) continue;
        if (c->normal == NormalLaw::Linear) {
          damping = std::max(damping, c->normalDamping);
        } else if (c->normal == NormalLaw::Hkk) {
          const double eStar =
              effectiveModulus(scene_.materials[kind.material], scene_.materials[scene_.walls[w].material]);
          const double kn = 4.0 / 3.0 * eStar * std::sqrt(kind.radiusMin);
          damping = std::max(damping, c->normalDamping * std::sqrt(std::pow(load / kn, 2.0 / 3.0)));
        }
      }
    });
    if (m.gain * damping < 0.5) continue;
    const std::string where = m.where.file + ":" + std::to_string(m.where.line) + ":" + std::to_string(m.where.column);
    scene_.warnings.push_back(where + ": warning: servo.gain = " + formatNumber(m.gain, 4) +
                              " m/s per N times the damping of its walls' contacts (up to " +
                              formatNumber(damping, 3) + " kg/s) is " + formatNumber(m.gain * damping, 3) +
                              ": at 1 or more the servo's speed flips sign each step (chatter); keep gain below " +
                              formatNumber(0.5 / damping, 3));
  }
}

// After the stages: motions of one wall that overlap in time, and walls too fast for the time step.
void SceneParser::checkMotions() {
  const auto& motions = scene_.motions;
  for (std::size_t a = 0; a < motions.size(); ++a)
    for (std::size_t b = 0; b < a; ++b) {
      if (motions[a].startedByStage || motions[b].startedByStage) continue;  // checked when the stage runs
      const double aEnd = motions[a].start + motions[a].duration, bEnd = motions[b].start + motions[b].duration;
      if (!(motions[a].start < bEnd && motions[b].start < aEnd)) continue;
      for (int w : motions[a].walls)
        if (std::find(motions[b].walls.begin(), motions[b].walls.end(), w) != motions[b].walls.end())
          src_.fail(motions[a].where, "this [[motion]] moves wall \"" + scene_.walls[w].name +
                                          "\" while the [[motion]] at " + lineOf(motions[b].where) +
                                          " still moves it; a wall takes one motion at a time (give it a later start "
                                          "or stop the other earlier)");
    }
  double smallest = kForever;
  forEachParticleKind(scene_, [&](const ParticleKind& kind) { smallest = std::min(smallest, kind.radiusMin); });
  warnOfServoChatter();
  const double dt = scene_.simulation.dt;
  for (const auto& m : motions)
    if (m.fastestPoint * dt > kWallStepPerRadius * smallest)
      src_.fail(m.where, "this [[motion]] moves its walls up to " + formatNumber(m.fastestPoint, 4) + " m/s, " +
                             formatNumber(m.fastestPoint * dt, 4) + " m per step of dt = " + formatNumber(dt, 4) +
                             " s: more than " + formatNumber(kWallStepPerRadius, 2) +
                             " of the smallest radius (" + formatNumber(smallest, 4) +
                             " m); a wall could pass a sphere between two steps. Lower the speed or dt");
}

}  // namespace silodem::scene::detail
