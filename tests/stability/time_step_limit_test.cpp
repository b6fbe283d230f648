// The time step at the parser's stability limit (scene::estimateTimeStep), undamped and frictionless,
// hertz and linear. Scenes are TOML text: the file that runs just below the limit is refused above it.
//
// Case: a sphere (R = 10 mm) on a floor under gravity, released at rest 1.5 ξs deep, ξs its static
// overlap (linear ξs = m g / kn; Hertz ξs = (m g / kn)^{2/3}, kn = 4/3 E* √R): it oscillates about ξs
// without leaving the floor. Energy E = ½ m v² + m g z + U(ξ), ξ = R - z, U = ½ kn ξ² (linear) or
// (2/5) kn ξ^{5/2} (Hertz); compared: the excitation E - E(ξs), at the release m g (R - 1.5 ξs) +
// U(1.5 ξs) - E(ξs).
// "Stable" over 1e5 steps at dt = 0.98 × the limit: leapfrog is symplectic, so the numerical orbit of a
// one-degree-of-freedom oscillator is a closed curve; E swings along it (by up to a factor 25 at
// ω dt = 1.96, linear) but its maxima neither grow nor decay. Checked: the largest excitation over the
// last 10 % of the steps within 1 % of that over the first 10 % (1e4 samples of the curve each), that
// one within 1 % of the release value (the orbit's top: for the linear law |ξ - ξs| never exceeds its
// initial value), and the sphere on the floor throughout.
// Linear: the limit 2/ω0, ω0 = √(kn/m), is sharp for one contact: at 1.02 × the limit the same run
// diverges (amplification 1.49 per step), so the check above can fail.
// Hertz: the limit is t_c/2 at the scene's characteristic speed, here the free fall across the domain
// (0.77 m/s); resting, the contact is softer than in that impact and ω dt stays about 1.2-1.3.
// About 0.2 s for the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "silodem/core/error.hpp"
#include "silodem/run/simulation.hpp"
#include "silodem/scene/parse.hpp"
#include "silodem/scene/timestep.hpp"

namespace silodem {
namespace {

constexpr double R = 0.01, density = 2500, g = 9.81;
constexpr double ballE = 1e5, floorE = 1e20, nu = 0.3;  // soft ball: ξs = 3.7 % of R (Hertz)
constexpr double linearKn = 300.0;                      // N/m: ξs = 3.4 % of R
const double mass = density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
const double eStar = 1.0 / ((1 - nu * nu) / ballE + (1 - nu * nu) / floorE);
const double hertzKn = 4.0 / 3.0 * eStar * std::sqrt(R);

bool isLinear(const std::string& law) { return law == "linear"; }

double staticOverlap(const std::string& law) {
  return isLinear(law) ? mass * g / linearKn : std::pow(mass * g / hertzKn, 2.0 / 3.0);
}

double elastic(const std::string& law, double overlap) {
  if (overlap <= 0) return 0.0;
  return isLinear(law) ? 0.5 * linearKn * overlap * overlap : 0.4 * hertzKn * overlap * overlap * std::sqrt(overlap);
}

std::string num(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

// The sphere is written touching the floor; the release point, 1.5 ξs into it, is set in the parsed
// scene (the limit depends on the materials, radii and speeds only, not on where the sphere starts).
std::string restingSphereToml(const std::string& law, double dt) {
  return "[simulation]\ndt = " + num(dt) +
         "\ngravity = [0, 0, -9.81]\n"
         "domain = { min = [-0.02, -0.02, -0.005], max = [0.02, 0.02, 0.025] }\n"
         "[[material]]\nname = \"ball\"\ndensity = 2500\nyoungs_modulus = " +
         num(ballE) +
         "\npoisson_ratio = 0.3\n"
         "[[material]]\nname = \"steel\"\ndensity = 7800\nyoungs_modulus = " +
         num(floorE) +
         "\npoisson_ratio = 0.3\n"
         "[[contact]]\nbetween = [\"ball\", \"steel\"]\nnormal = \"" +
         law + "\"\n" + (isLinear(law) ? "normal_stiffness = " + num(linearKn) + "\n" : std::string()) +
         "[[wall]]\nname = \"floor\"\nmaterial = \"steel\"\n"
         "vertices = [[-0.02, -0.02, 0], [0.02, -0.02, 0], [0.02, 0.02, 0], [-0.02, 0.02, 0]]\n"
         "[[stage]]\ncreate = { particles = [ { position = [0, 0, 0.01], radius = 0.01, material = \"ball\" } ] }\n"
         "[[stage]]\nrun = 1.0\n";
}

std::vector<scene::ParticleInit>& created(scene::Scene& s) {
  return std::get<std::vector<scene::ParticleInit>>(std::get<scene::CreateAction>(s.stages[0].action).what);
}

scene::Scene restingSphere(const std::string& law, double dt) {
  scene::Scene s = scene::parseSceneText(restingSphereToml(law, dt), "scene.toml");
  created(s)[0].position.z() = R - 1.5 * staticOverlap(law);
  return s;
}

// Of the scene text written with a dt far below any limit (the estimate does not depend on dt).
double stabilityLimit(const std::string& text) {
  return scene::estimateTimeStep(scene::parseSceneText(text, "scene.toml")).stabilityLimit;
}

struct Orbit {
  double initial = 0;  // the excitation at the release, closed form
  double firstMax = 0, lastMax = 0, largest = 0, smallestOverlap = 1e300, largestOverlap = 0;
  bool finite = true;
};

Orbit oscillate(const scene::Scene& s, const std::string& law, std::int64_t steps) {
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  const auto& st = sim.world().store;
  const double xs = staticOverlap(law);
  const double minimum = mass * g * (R - xs) + elastic(law, xs);
  Orbit orbit;
  orbit.initial = mass * g * (R - 1.5 * xs) + elastic(law, 1.5 * xs) - minimum;
  const std::int64_t window = steps / 10;
  for (std::int64_t n = 1; n <= steps; ++n) {
    sim.advanceSteps(1);
    if (st.owned == 0) {  // thrown out of the domain
      orbit.finite = false;
      break;
    }
    const Vec3& x = st.position[0];
    if (!x.allFinite() || !st.velocity[0].allFinite()) {
      orbit.finite = false;
      break;
    }
    const double overlap = R - x.z();
    const double excitation =
        0.5 * mass * st.velocity[0].squaredNorm() + mass * g * x.z() + elastic(law, overlap) - minimum;
    if (n <= window) orbit.firstMax = std::max(orbit.firstMax, excitation);
    if (n > steps - window) orbit.lastMax = std::max(orbit.lastMax, excitation);
    orbit.largest = std::max(orbit.largest, excitation);
    orbit.smallestOverlap = std::min(orbit.smallestOverlap, overlap);
    orbit.largestOverlap = std::max(orbit.largestOverlap, overlap);
  }
  return orbit;
}

void expectStableJustBelow(const std::string& law) {
  const double limit = stabilityLimit(restingSphereToml(law, 1e-9));
  const double dt = 0.98 * limit;
  const Orbit orbit = oscillate(restingSphere(law, dt), law, 100000);
  ASSERT_TRUE(orbit.finite);
  EXPECT_NEAR(orbit.lastMax / orbit.firstMax, 1.0, 0.01) << "no secular growth (nor decay) of the energy";
  EXPECT_NEAR(orbit.firstMax / orbit.initial, 1.0, 0.01) << "the orbit's top is the release point";
  EXPECT_GT(orbit.smallestOverlap, 0.0) << "the sphere must stay on the floor";
  const double xs = staticOverlap(law);
  std::printf(
      "[ measured ] %s, dt = 0.98 x %.6g s: largest excitation last/first 10 %% = %.8f, first/release "
      "%.8f; overlap %.4f..%.4f of xi_s\n",
      law.c_str(), limit, orbit.lastMax / orbit.firstMax, orbit.firstMax / orbit.initial, orbit.smallestOverlap / xs,
      orbit.largestOverlap / xs);
}

TEST(TimeStepLimit, HertzJustBelowTheLimitKeepsTheEnergyBounded) { expectStableJustBelow("hertz"); }

TEST(TimeStepLimit, LinearJustBelowTheLimitKeepsTheEnergyBounded) {
  expectStableJustBelow("linear");
  // The sphere has one contact: the limit 2/ω0 is exact for it.
  const double limit = stabilityLimit(restingSphereToml("linear", 1e-9));
  EXPECT_NEAR(limit, 2.0 / std::sqrt(linearKn / mass), 1e-12 * limit);
  // Above the limit (a scene built past the parser): the same run diverges within a few dozen steps.
  scene::Scene s = restingSphere("linear", 0.98 * limit);
  s.simulation.dt = 1.02 * limit;
  bool diverged = false;
  try {
    const Orbit orbit = oscillate(s, "linear", 1000);
    diverged = !orbit.finite || orbit.largest > 100 * orbit.initial;
  } catch (const RunError&) {
    diverged = true;  // the solver reports the runaway particle
  }
  EXPECT_TRUE(diverged) << "at 1.02 x the limit the run should diverge";
}

// The number after `key` in `text` (NaN if absent).
double numberAfter(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + at + key.size(), nullptr);
}

// 1.02 × the limit: refused, the message naming dt (6 digits) and the limit (3 digits, rounded down).
TEST(TimeStepLimit, JustAboveTheLimitIsRefusedByTheParser) {
  for (const std::string law : {"hertz", "linear"}) {
    SCOPED_TRACE(law);
    const double limit = stabilityLimit(restingSphereToml(law, 1e-9));
    EXPECT_NO_THROW((void)scene::parseSceneText(restingSphereToml(law, 0.98 * limit), "scene.toml"));
    const double dt = 1.02 * limit;
    try {
      (void)scene::parseSceneText(restingSphereToml(law, dt), "scene.toml");
      ADD_FAILURE() << "dt = " << dt << " s above the limit " << limit << " s was accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("is above the stability limit"), std::string::npos) << what;
      EXPECT_NEAR(numberAfter(what, "dt = ") / dt, 1.0, 1e-5) << what;
      const double stated = numberAfter(what, "stability limit ");
      EXPECT_LE(stated, limit) << what;
      EXPECT_GT(stated, limit * (1 - 1e-2)) << what;
    }
  }
}

// A chain of 3 spheres squeezed between a floor and a ceiling (overlap δ on each of its 4 contacts),
// linear contacts (kn = 1000 N/m on every contact), no gravity, the bottom sphere released at 1 mm/s.
// A tube of four side walls just touching the spheres keeps the squeezed chain from buckling sideways
// (physical: each contact's load F gives a lateral stiffness -F/2R; rounding seeds it).
// Undamped, the excitation ½ m Σ v² + Σ ½ kn ξ² - 4 × ½ kn δ² is bounded only if ω dt < 2 for every
// normal mode. The chain's fastest mode (a fixed-fixed chain of N masses and N+1 springs) is
// ω_N = 2 √(kn/m) sin(Nπ/(2N+2)), 1.848 √(kn/m) for N = 3. The parser's limit is 2/ω0 of one pair
// contact, ω0 = √(kn/m*), m* = m/2: 2√2 sin(3π/8) / 2 = 1.31 times 2/ω_N.
// Stable: the largest excitation over the last 10 % of 1e5 steps within 1 % of the largest over the
// first 10 % (as above). At 0.98 × 2/ω_N it is; at 0.98 × the parser's limit ω_N dt = 2.56 > 2 and the
// run diverges (×4.3 per step) although the parser accepts it: DISABLED_, a defect of the limit
// (reported), not of the test. About 0.1 s.
constexpr double chainKn = 1000, chainDelta = 1e-4;                           // N/m; m, the overlap of each contact
constexpr double chainTop = 2 * (R - chainDelta) + 2 * (2 * R - chainDelta);  // the ceiling's height

// Written touching (ceiling at 6 R); the squeeze is set in the parsed scene, as above.
std::string chainToml(double dt) {
  return "[simulation]\ndt = " + num(dt) +
         "\ndomain = { min = [-0.02, -0.02, -0.01], max = [0.02, 0.02, 0.08] }\n"
         "[[material]]\nname = \"ball\"\ndensity = 2500\nyoungs_modulus = 1e7\npoisson_ratio = 0.3\n"
         "[[contact]]\nbetween = [\"ball\", \"ball\"]\nnormal = \"linear\"\nnormal_stiffness = " +
         num(chainKn) +
         "\n[[wall]]\nname = \"floor\"\nmaterial = \"ball\"\n"
         "vertices = [[-0.02, -0.02, 0], [0.02, -0.02, 0], [0.02, 0.02, 0], [-0.02, 0.02, 0]]\n"
         "[[wall]]\nname = \"ceiling\"\nmaterial = \"ball\"\n"
         "vertices = [[-0.02, -0.02, 0.06], [-0.02, 0.02, 0.06], [0.02, 0.02, 0.06], [0.02, -0.02, 0.06]]\n"
         "[[wall]]\nname = \"x0\"\nmaterial = \"ball\"\n"
         "vertices = [[-0.01, -0.01, 0], [-0.01, 0.01, 0], [-0.01, 0.01, 0.06], [-0.01, -0.01, 0.06]]\n"
         "[[wall]]\nname = \"x1\"\nmaterial = \"ball\"\n"
         "vertices = [[0.01, -0.01, 0], [0.01, -0.01, 0.06], [0.01, 0.01, 0.06], [0.01, 0.01, 0]]\n"
         "[[wall]]\nname = \"y0\"\nmaterial = \"ball\"\n"
         "vertices = [[-0.01, -0.01, 0], [-0.01, -0.01, 0.06], [0.01, -0.01, 0.06], [0.01, -0.01, 0]]\n"
         "[[wall]]\nname = \"y1\"\nmaterial = \"ball\"\n"
         "vertices = [[-0.01, 0.01, 0], [0.01, 0.01, 0], [0.01, 0.01, 0.06], [-0.01, 0.01, 0.06]]\n"
         "[[stage]]\ncreate = { particles = [ { position = [0, 0, 0.01], velocity = [0, 0, 0.001], radius = 0.01, "
         "material = \"ball\" }, { position = [0, 0, 0.03], radius = 0.01, material = \"ball\" }, "
         "{ position = [0, 0, 0.05], radius = 0.01, material = \"ball\" } ] }\n"
         "[[stage]]\nrun = 1.0\n";
}

// Through the parser (which must accept dt), then squeezed; throws RunError if the solver gives up.
Orbit runChain(double dt) {
  scene::Scene s = scene::parseSceneText(chainToml(dt), "scene.toml");
  for (int k = 0; k < 3; ++k) created(s)[k].position.z() = R - chainDelta + k * (2 * R - chainDelta);
  for (auto& v : s.walls[1].vertices) v.z() = chainTop;
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  const auto& st = sim.world().store;
  Orbit orbit;
  orbit.initial = 0.5 * mass * 1e-6;
  const std::int64_t steps = 100000, window = steps / 10;
  auto spring = [](double overlap) { return overlap > 0 ? 0.5 * chainKn * overlap * overlap : 0.0; };
  for (std::int64_t n = 1; n <= steps; ++n) {
    sim.advanceSteps(1);
    if (st.owned != 3) {  // thrown out of the domain
      orbit.finite = false;
      break;
    }
    double z[3], e = -4 * spring(chainDelta);
    for (std::size_t i = 0; i < st.owned; ++i) {
      e += 0.5 * mass * st.velocity[i].squaredNorm() + spring(std::abs(st.position[i].x())) +
           spring(std::abs(st.position[i].y()));  // the tube's walls
      z[st.id[i]] = st.position[i].z();
    }
    e += spring(R - z[0]) + spring(2 * R - (z[1] - z[0])) + spring(2 * R - (z[2] - z[1])) +
         spring(R - (chainTop - z[2]));
    if (!std::isfinite(e)) {
      orbit.finite = false;
      break;
    }
    if (n <= window) orbit.firstMax = std::max(orbit.firstMax, e);
    if (n > steps - window) orbit.lastMax = std::max(orbit.lastMax, e);
  }
  return orbit;
}

double fastestChainMode() { return 2 * std::sqrt(chainKn / mass) * std::sin(3 * std::numbers::pi / 8); }

TEST(TimeStepLimit, LinearChainBetweenWallsIsStableBelowTwoOverItsFastestMode) {
  const double dt = 0.98 * 2 / fastestChainMode();
  const Orbit orbit = runChain(dt);
  ASSERT_TRUE(orbit.finite);
  EXPECT_NEAR(orbit.lastMax / orbit.firstMax, 1.0, 0.01);
  std::printf(
      "[ measured ] chain at 0.98 x 2/omega_N = %.6g s (%.4f of the parser's limit): largest excitation "
      "last/first 10 %% = %.8f, first/initial %.4f\n",
      dt, dt / stabilityLimit(chainToml(1e-9)), orbit.lastMax / orbit.firstMax, orbit.firstMax / orbit.initial);
}

// The parser cannot know how many contacts a sphere will have, so between the dense-packing bound and
// the one-contact limit it warns (at dt's location) instead of refusing; below the dense bound it is
// silent. This chain (fastest mode 1.85 √(kn/m)) is stable up to 0.77 of the one-contact limit, the
// dense bound (a fastest mode 2 ω0 of a pair, 2.83 √(kn/m)) sits at 0.5 of it: below the chain's own.
TEST(TimeStepLimit, AStepAboveTheDenseBoundIsWarned) {
  const scene::TimeStepEstimate est = scene::estimateTimeStep(scene::parseSceneText(chainToml(1e-9), "scene.toml"));
  EXPECT_NEAR(est.denseLimit / est.stabilityLimit, 0.5, 1e-12) << "undamped: ω0 dt <= 2 against 2 ω0 dt <= 2";
  EXPECT_LT(est.denseLimit, 2 / fastestChainMode()) << "the warning comes before the chain's own limit";
  const auto warned = scene::parseSceneText(chainToml(1.01 * est.denseLimit), "scene.toml").warnings;
  ASSERT_EQ(warned.size(), 1u);
  EXPECT_EQ(warned[0].rfind("scene.toml:2:", 0), 0u) << warned[0];
  EXPECT_NE(warned[0].find("above the bound for a dense packing"), std::string::npos) << warned[0];
  EXPECT_TRUE(scene::parseSceneText(chainToml(est.denseLimit), "scene.toml").warnings.empty());
}

// The chain at the largest step the parser accepts without a warning keeps its energy bounded.
TEST(TimeStepLimit, LinearChainBetweenWallsAtTheDenseBoundKeepsTheEnergyBounded) {
  const scene::TimeStepEstimate est = scene::estimateTimeStep(scene::parseSceneText(chainToml(1e-9), "scene.toml"));
  EXPECT_NEAR(est.stabilityLimit, 2.0 / std::sqrt(chainKn / (mass / 2)), 1e-12 * est.stabilityLimit)
      << "one pair contact sets the limit";
  const Orbit orbit = runChain(est.denseLimit);
  ASSERT_TRUE(orbit.finite);
  EXPECT_NEAR(orbit.lastMax / orbit.firstMax, 1.0, 0.01);
}

}  // namespace
}  // namespace silodem
