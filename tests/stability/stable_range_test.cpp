// The derived stable range (scene/timestep.hpp) on the cases a silo's bed is made of: columns of 1, 2
// and 3 spheres on a floor and a random bed of 100 in a box, linear and hkk contacts, damping ratios 0 to 0.9.
// Each runs at the largest dt that `check` accepts without a warning (the dense-packing bound):
// - every particle stays (none thrown out of the domain, every state finite);
// - with damping the bed comes to rest: the kinetic energy per particle falls below 1e-20 of m g R
//   (round-off of the velocities: 1e-16 of √(g R) gives 1e-32);
// - without damping the energy does not grow: the largest excitation (kinetic + gravitational +
//   elastic energy above the resting state) over the last tenth of 1e5 steps is within 1 % of the
//   largest over the first tenth (leapfrog is symplectic: a stable orbit's energy swings but its maxima
//   neither grow nor decay). Columns start at rest at their static overlaps with a small kick; the
//   undamped bed starts from the packing the damped one settles into (resting contacts, a small kick).
// And a dt just above the printed one-contact limit is refused, one between the two bounds warned.
// About 10 s for the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "silodem/core/error.hpp"
#include "silodem/core/sphere.hpp"
#include "silodem/run/simulation.hpp"
#include "silodem/scene/parse.hpp"
#include "silodem/scene/timestep.hpp"

namespace silodem {
namespace {

constexpr double R = 0.01, density = 2500, g = 9.81, nu = 0.3;
constexpr double ballE = 1e6, rigidE = 1e20;  // hkk: static overlap 0.8 % of R under one sphere's weight
constexpr double linearKn = 3000.0;          // N/m: 0.34 % of R under one sphere's weight
constexpr double half = 0.05;                // the box: [-half, half]² in x, y, 0.3 m high
constexpr double top = 0.3;
const double mass = sphereMass(density, R);

std::string num(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

bool isLinear(const std::string& law) { return law == "linear"; }

// Contact stiffness kn (linear: N/m; hkk: N/m^1.5) of a pair and of a sphere on the (rigid) walls.
double knPair(const std::string& law) {
  return isLinear(law) ? linearKn : 4.0 / 3.0 * (ballE / (2 * (1 - nu * nu))) * std::sqrt(R / 2);
}
double knWall(const std::string& law) {
  return isLinear(law) ? linearKn
                       : 4.0 / 3.0 / ((1 - nu * nu) / ballE + (1 - nu * nu) / rigidE) * std::sqrt(R);
}

// γn that gives the contact (reduced mass m*) the damping ratio ζ: linear at its kn, hkk linearised at
// the overlap the parser uses (the impact at the free fall across the domain).
double dampingFor(const std::string& law, double zeta, double kn, double mStar) {
  if (isLinear(law)) return 2 * zeta * std::sqrt(kn * mStar);
  const double v = std::sqrt(2 * g * (top + 0.005));
  const double overlap = std::pow(5 * mStar * v * v / (4 * kn), 0.4);
  return 2 * zeta * std::sqrt(1.5 * kn * std::sqrt(overlap) * mStar) / std::sqrt(overlap);
}

struct Sphere {
  Vec3 x, v;
};

// The scene with `count` spheres: a random fill, or a list at rest on a sparse lattice (placeholders the
// tests then move to their starting state, since the parser refuses overlapping particles).
std::string sceneToml(const std::string& law, double zeta, double dt, std::size_t count, double runTime,
                      bool random = false) {
  auto contact = [&](const char* other, double kn, double mStar) {
    return "[[contact]]\nbetween = [\"ball\", \"" + std::string(other) + "\"]\nnormal = \"" +
           (isLinear(law) ? "linear" : "hkk") + "\"\n" +
           (isLinear(law) ? "normal_stiffness = " + num(kn) + "\n" : std::string()) +
           "normal_damping = " + num(dampingFor(law, zeta, kn, mStar)) + "\n";
  };
  auto wall = [](const char* name, const std::string& vertices) {
    return "[[wall]]\nname = \"" + std::string(name) + "\"\nmaterial = \"rigid\"\nvertices = " + vertices + "\n";
  };
  const std::string h = num(half), t = num(top);
  std::string text = "[simulation]\ndt = " + num(dt) +
                     "\ngravity = [0, 0, -9.81]\ndomain = { min = [-" + h + ", -" + h + ", -0.005], max = [" + h +
                     ", " + h + ", " + t + "] }\n"
                     "[[material]]\nname = \"ball\"\ndensity = 2500\nyoungs_modulus = " +
                     num(ballE) +
                     "\npoisson_ratio = 0.3\n"
                     "[[material]]\nname = \"rigid\"\ndensity = 7800\nyoungs_modulus = " +
                     num(rigidE) + "\npoisson_ratio = 0.3\n" + contact("ball", knPair(law), mass / 2) +
                     contact("rigid", knWall(law), mass);
  text += wall("floor", "[[-" + h + ", -" + h + ", 0], [" + h + ", -" + h + ", 0], [" + h + ", " + h + ", 0], [-" + h +
                            ", " + h + ", 0]]");
  text += wall("x0", "[[-" + h + ", -" + h + ", 0], [-" + h + ", " + h + ", 0], [-" + h + ", " + h + ", " + t +
                         "], [-" + h + ", -" + h + ", " + t + "]]");
  text += wall("x1", "[[" + h + ", -" + h + ", 0], [" + h + ", -" + h + ", " + t + "], [" + h + ", " + h + ", " + t +
                         "], [" + h + ", " + h + ", 0]]");
  text += wall("y0", "[[-" + h + ", -" + h + ", 0], [-" + h + ", -" + h + ", " + t + "], [" + h + ", -" + h + ", " +
                         t + "], [" + h + ", -" + h + ", 0]]");
  text += wall("y1", "[[-" + h + ", " + h + ", 0], [" + h + ", " + h + ", 0], [" + h + ", " + h + ", " + t + "], [-" +
                         h + ", " + h + ", " + t + "]]");
  if (random) {
    text += "[[stage]]\ncreate = { random = { min = [-" + num(half - R) + ", -" + num(half - R) + ", " + num(R) +
            "], max = [" + num(half - R) + ", " + num(half - R) + ", " + num(top - R) + "], count = " +
            std::to_string(count) + " }, radius = " + num(R) + ", material = \"ball\" }\n";
  } else {
    text += "[[stage]]\ncreate = { particles = [";
    for (std::size_t k = 0; k < count; ++k) {
      const double x = 0.021 * (static_cast<double>(k % 4) - 1.5), y = 0.021 * (static_cast<double>(k / 4 % 4) - 1.5);
      const double z = 0.0105 + 0.021 * static_cast<double>(k / 16);
      text += " { position = [" + num(x) + ", " + num(y) + ", " + num(z) + "], radius = " + num(R) +
              ", material = \"ball\" },";
    }
    text.back() = ' ';
    text += "] }\n";
  }
  text += "[[stage]]\nrun = " + num(runTime) + "\n";
  return text;
}

// Overlap under a load F: linear F/kn, Hertz (F/kn)^(2/3).
double overlapUnder(const std::string& law, double force, double kn) {
  return isLinear(law) ? force / kn : std::pow(force / kn, 2.0 / 3.0);
}
double elastic(const std::string& law, double overlap, double kn) {
  if (overlap <= 0) return 0.0;
  return isLinear(law) ? 0.5 * kn * overlap * overlap : 0.4 * kn * overlap * overlap * std::sqrt(overlap);
}

// A column of n spheres resting on the floor at its static overlaps, each given a small vertical kick.
std::vector<Sphere> column(const std::string& law, int n) {
  std::vector<Sphere> spheres;
  double z = R - overlapUnder(law, n * mass * g, knWall(law));
  for (int k = 0; k < n; ++k) {
    const double kick = 0.002 * (k + 1) * std::sqrt(g * R);
    spheres.push_back({Vec3(0, 0, z), Vec3(0, 0, k % 2 ? -kick : kick)});
    z += 2 * R - overlapUnder(law, (n - 1 - k) * mass * g, knPair(law));
  }
  return spheres;
}

// The energy of the state: kinetic, gravitational, elastic (pairs and the five walls).
double energy(const particles::ParticleStore& st, const std::string& law) {
  double e = 0;
  for (std::size_t i = 0; i < st.owned; ++i) {
    const Vec3& x = st.position[i];
    e += 0.5 * mass * st.velocity[i].squaredNorm() + mass * g * x.z();
    for (double gap : {x.z(), x.x() + half, half - x.x(), x.y() + half, half - x.y()})
      e += elastic(law, R - gap, knWall(law));
    for (std::size_t j = i + 1; j < st.owned; ++j)
      e += elastic(law, 2 * R - (x - st.position[j]).norm(), knPair(law));
  }
  return e;
}

struct Outcome {
  bool kept = true;                  // every particle there and finite throughout
  double firstMax = 0, lastMax = 0;  // the largest excitation, first and last tenth of the steps
  double kineticPerParticle = 0;     // J, at the end
  std::vector<Sphere> final;
};

// Parses the scene and, unless it fills at random, puts its spheres in the starting state.
Outcome run(const std::string& text, const std::vector<Sphere>& start, const std::string& law, std::int64_t steps,
            bool measureEnergy) {
  scene::Scene s = scene::parseSceneText(text, "scene.toml");
  EXPECT_TRUE(s.warnings.empty()) << (s.warnings.empty() ? "" : s.warnings[0]);
  if (!start.empty()) {
    auto& list = std::get<std::vector<scene::ParticleInit>>(std::get<scene::CreateAction>(s.stages[0].action).what);
    for (std::size_t k = 0; k < start.size(); ++k) {
      list[k].position = start[k].x;
      list[k].velocity = start[k].v;
    }
  }
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  const auto& st = sim.world().store;
  const std::size_t n = st.owned;
  Outcome out;
  // The excitation: the energy above the resting state the run starts from (its potential energy; the
  // kick is all the excitation there is).
  const double resting = measureEnergy ? energy(st, law) - sim.world().kineticEnergy() : 0.0;
  const std::int64_t window = steps / 10, every = 10;
  for (std::int64_t k = 1; k <= steps; ++k) {
    sim.advanceSteps(1);
    if (st.owned != n) {
      out.kept = false;
      break;
    }
    if (!measureEnergy || k % every) continue;
    const double e = energy(st, law) - resting;
    if (!std::isfinite(e)) {
      out.kept = false;
      break;
    }
    if (k <= window) out.firstMax = std::max(out.firstMax, e);
    if (k > steps - window) out.lastMax = std::max(out.lastMax, e);
  }
  for (std::size_t i = 0; i < st.owned; ++i) {
    out.kept = out.kept && st.position[i].allFinite() && st.velocity[i].allFinite();
    out.final.push_back({st.position[i], st.velocity[i]});
  }
  out.kineticPerParticle = st.owned ? sim.world().kineticEnergy() / static_cast<double>(st.owned) : 0.0;
  return out;
}

// The dense-packing bound for the scene (the largest dt without a warning).
scene::TimeStepEstimate estimate(const std::string& law, double zeta, std::size_t count, bool random = false) {
  return scene::estimateTimeStep(scene::parseSceneText(sceneToml(law, zeta, 1e-9, count, 1.0, random), "scene.toml"));
}

void expectStableAtTheDenseBound(const std::string& law, double zeta, const std::vector<Sphere>& start,
                                 const std::string& what) {
  SCOPED_TRACE(what + ", " + law + ", damping ratio " + num(zeta));
  const double dt = estimate(law, zeta, start.size()).denseLimit;
  const std::int64_t steps = 100000;
  const Outcome o = run(sceneToml(law, zeta, dt, start.size(), 2 * steps * dt), start, law, steps, zeta == 0);
  ASSERT_TRUE(o.kept) << "a particle was lost or turned non-finite";
  if (zeta == 0) {
    EXPECT_LE(o.lastMax, 1.01 * o.firstMax) << "the energy grew: " << o.firstMax << " -> " << o.lastMax << " J";
    std::printf("[ measured ] %s %s zeta 0: dt %.4g s, largest excitation last/first tenth %.6f\n", what.c_str(),
                law.c_str(), dt, o.lastMax / o.firstMax);
  } else {
    EXPECT_LT(o.kineticPerParticle, 1e-20 * mass * g * R) << "not at rest";
  }
}

TEST(StableRange, ColumnsAtTheDenseBoundStayAndComeToRest) {
  for (const std::string law : {"linear", "hkk"})
    for (int n : {1, 2, 3})
      for (double zeta : {0.0, 0.3, 0.6, 0.9})
        expectStableAtTheDenseBound(law, zeta, column(law, n), "column of " + std::to_string(n));
}

TEST(StableRange, RandomBedAtTheDenseBoundStaysAndComesToRest) {
  for (const std::string law : {"linear", "hkk"}) {
    // A random bed poured and settled with damping at the dense bound.
    const double settleZeta = 0.6;
    const std::int64_t count = 100;
    const double dt = estimate(law, settleZeta, count, true).denseLimit;
    const Outcome settled = run(sceneToml(law, settleZeta, dt, count, 2e5 * dt, true), {}, law, 100000, false);
    ASSERT_TRUE(settled.kept) << law;
    EXPECT_LT(settled.kineticPerParticle, 1e-20 * mass * g * R) << law << ": the damped bed is not at rest";
    // The settled packing, kicked, with each damping ratio.
    std::vector<Sphere> bed = settled.final;
    for (std::size_t k = 0; k < bed.size(); ++k)
      bed[k].v = Vec3(0, 0, (k % 2 ? -1.0 : 1.0) * 0.0002 * std::sqrt(g * R));
    for (double zeta : {0.0, 0.3, 0.9}) expectStableAtTheDenseBound(law, zeta, bed, "random bed of 100");
  }
}

// Just above the printed one-contact limit (rounded down, as printed): refused; between the bounds:
// a warning; at the dense bound: silent.
TEST(StableRange, AboveTheLimitIsRefusedAndBetweenTheBoundsWarned) {
  for (const std::string law : {"linear", "hkk"})
    for (double zeta : {0.0, 0.5, 0.9}) {
      SCOPED_TRACE(law + " " + num(zeta));
      const auto est = estimate(law, zeta, 2);
      EXPECT_LT(est.denseLimit, est.stabilityLimit);
      EXPECT_TRUE(scene::parseSceneText(sceneToml(law, zeta, est.denseLimit, 2, 1), "s.toml").warnings.empty());
      const auto between =
          scene::parseSceneText(sceneToml(law, zeta, 0.5 * (est.denseLimit + est.stabilityLimit), 2, 1), "s.toml");
      ASSERT_EQ(between.warnings.size(), 1u);
      EXPECT_NE(between.warnings[0].find("dense packing"), std::string::npos) << between.warnings[0];
      EXPECT_NO_THROW((void)scene::parseSceneText(sceneToml(law, zeta, est.stabilityLimit, 2, 1), "s.toml"));
      EXPECT_THROW((void)scene::parseSceneText(sceneToml(law, zeta, 1.001 * est.stabilityLimit, 2, 1), "s.toml"),
                   InputError);
    }
}

}  // namespace
}  // namespace silodem
