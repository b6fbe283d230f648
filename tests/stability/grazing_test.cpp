// Grazing contact with walls that share an edge or a vertex: a frictionless sphere (no damping, so the
// motion must conserve energy) sliding or grazing across
//   1. the diagonal of a square floor split into two triangles,
//   2. the centre of a floor made of a fan of 4 or 8 triangles,
//   3. the kink between a floor and a ramp, convex (ramp falling away) and concave (ramp rising).
// Both elastic laws, hertz (F = kn ξ^{3/2}, U = 2/5 kn ξ^{5/2}, kn = 4/3 E* √R) and linear (F = kn ξ,
// U = ½ kn ξ²); the walls are rigid (E = 1e20 Pa), so E* = E / (1 - ν²) to 1e-13.
//
// What is measured, every step n (velocities are v(n), at the positions' time):
//   energy   E(n) = ½ m v² + m g z + Σ U(R - d_w), the sum over the walls the solver reports a force on,
//            d_w the distance from the centre to polygon w computed here (plane distance when the
//            projection falls inside the polygon, else distance to the nearest edge segment).
//   contacts World::contactCount.
//   force    F(n) = Σ_w wallForces()[w] (the total force of the sphere on the walls) and the step-to-step
//            change |F(n) - F(n-1)|; and each reported wall force against the law's F(R - d_w).
//
// Energy tolerance. Leapfrog (velocity Verlet) conserves a modified energy; the true energy of an
// oscillation of energy E_osc about its equilibrium wanders from it by at most (ω dt)²/4 E_osc for a
// harmonic oscillator (ω² = k/m). Allowed here: |E(n) - E(0)| <= (ω_max dt)² E_osc, four times that
// bound, with ω_max from the stiffest linearised contact, k = dF/dξ (hertz 3/2 kn ξ^{1/2}, linear kn) at
// the larger of the largest overlap stated below and the largest the run reaches. E_osc is the energy of
// the normal motion: ½ m v_n² for a grazing impact; for a slide E(0) minus the energy at rest at the
// equilibrium overlap ξ_g = (m g / kn)^{2/3} (linear: m g / kn), plus ½ m v_n² of the ramp's impact at a
// concave kink. With dt below, (ω_max dt)² ≈ 1e-3. A contact appearing or vanishing with an overlap ξ
// changes E by U(ξ): U(ξ_g) ≈ 2 E_osc for a slide, some 2000 times the tolerance.
//
// Time step: dt = t_c / 100. Grazing impacts: t_c the closed-form contact time at the normal speed v_n,
// hertz 3.2181 (m / kn)^{2/5} v_n^{-1/5}, linear π √(m / kn). Slides: t_c = π / ω(1.5 ξ_g), half the
// period of a small oscillation at the slide's largest overlap (or the ramp impact's t_c if shorter).
//
// Enabled tests: about 0.3 s; with the disabled ones (--gtest_also_run_disabled_tests) about 2 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

using scene::NormalLaw;
using Polygon = std::vector<Vec3>;

constexpr double R = 0.01, density = 2500, youngs = 1e7, poisson = 0.3, rigidYoungs = 1e20, g = 9.81;
constexpr double linearStiffness = 6000;  // N/m: about the same gravity overlap as hertz (1.7e-5 m)
const double mass = density * 4.0 / 3.0 * std::numbers::pi * R * R * R;

// The contact law in closed form.
struct Law {
  NormalLaw law;
  double kn;
  const char* name() const { return law == NormalLaw::Hertz ? "hertz" : "linear"; }
  double force(double xi) const {
    if (xi <= 0) return 0;
    return law == NormalLaw::Hertz ? kn * xi * std::sqrt(xi) : kn * xi;
  }
  double energy(double xi) const {
    if (xi <= 0) return 0;
    return law == NormalLaw::Hertz ? 0.4 * kn * xi * xi * std::sqrt(xi) : 0.5 * kn * xi * xi;
  }
  double stiffness(double xi) const { return law == NormalLaw::Hertz ? 1.5 * kn * std::sqrt(xi) : kn; }
  double overlapFor(double f) const { return law == NormalLaw::Hertz ? std::pow(f / kn, 2.0 / 3.0) : f / kn; }
  double omega(double xi) const { return std::sqrt(stiffness(xi) / mass); }
  // Closed-form contact time of a normal impact at speed v.
  double contactTime(double v) const {
    return law == NormalLaw::Hertz ? 3.2181 * std::pow(mass / kn, 0.4) * std::pow(v, -0.2)
                                   : std::numbers::pi * std::sqrt(mass / kn);
  }
  // Largest overlap of a normal impact at speed v: ½ m v² = U(ξ).
  double impactOverlap(double v) const {
    return law == NormalLaw::Hertz ? std::pow(1.25 * mass * v * v / kn, 0.4) : v * std::sqrt(mass / kn);
  }
};

Law lawOf(NormalLaw law) {
  if (law == NormalLaw::Linear) return {law, linearStiffness};
  const double eStar = 1.0 / ((1 - poisson * poisson) / youngs + (1 - poisson * poisson) / rigidYoungs);
  return {law, 4.0 / 3.0 * eStar * std::sqrt(R)};
}

// Distance from p to a planar convex polygon, and whether the nearest point is inside the face; only on
// the active side (right-hand-rule normal), else infinite.
struct Distance {
  double d;
  bool face;
};

Distance polygonDistance(const Polygon& v, const Vec3& p) {
  Vec3 n = Vec3::Zero();
  for (std::size_t k = 0; k < v.size(); ++k) n += v[k].cross(v[(k + 1) % v.size()]);
  n.normalize();
  const double h = (p - v[0]).dot(n);
  if (h <= 0) return {std::numeric_limits<double>::infinity(), false};
  const Vec3 q = p - h * n;
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Vec3& a = v[k];
    const Vec3 e = v[(k + 1) % v.size()] - a;
    if ((q - a).dot(n.cross(e)) < 0) inside = false;
    const double s = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (a + s * e)).norm());
  }
  return inside ? Distance{h, true} : Distance{best, false};
}

struct Case {
  std::string name;
  NormalLaw law = NormalLaw::Hertz;
  std::vector<Polygon> walls;
  Vec3 x0 = Vec3::Zero(), v0 = Vec3::Zero();
  bool gravity = true;
  double dt = 0;
  std::int64_t steps = 0;
  double oscillationEnergy = 0;           // J, E_osc
  double omegaMax = 0;                    // 1/s
  std::function<bool(const Vec3&)> near;  // the centre is near the shared feature
  bool trace = false;                     // print the steps on which a wall's contact starts or ends
};

struct Measured {
  double maxGain = 0, maxLoss = 0;  // J, largest E(n) - E(0) and E(0) - E(n)
  double tolerance = 0;             // J
  std::int64_t maxContacts = 0;
  std::int64_t doubleSteps = 0;       // steps with two contacts
  bool doubleOffFace = false;         // two contacts at once, one of them not a face contact
  double jumpNear = 0, jumpAway = 0;  // N, largest |F(n) - F(n-1)| with the centre near / away from the feature
  std::int64_t nearSteps = 0, awaySteps = 0;
  double forceError = 0;                                  // largest |F_w| - F(R - d_w), relative to the largest force
  double overlapExcess = 0;                               // m, largest d_w - min_w' d_w' over the reported walls
  double maxForce = 0;                                    // N
  double largestOverlap = 0;                              // m
  double finalDrift = 0;                                  // J, E(end) - E(0)
  Vec3 position = Vec3::Zero(), velocity = Vec3::Zero();  // at the end
  std::vector<Vec3> forces;                               // F(n), for comparisons between runs
};

scene::Scene sceneOf(const Case& c) {
  auto s =
      testing::emptyScene(c.dt, Vec3(-0.2, -0.2, -0.2), Vec3(0.2, 0.2, 0.2), c.gravity ? Vec3(0, 0, -g) : Vec3::Zero());
  const int ball = testing::addMaterial(s, "ball", density, youngs, poisson);
  const int rigid = testing::addMaterial(s, "rigid", 7800, rigidYoungs, poisson);
  auto& contact = testing::addContact(s, ball, rigid, c.law);
  if (c.law == NormalLaw::Linear) contact.normalStiffness = linearStiffness;
  for (std::size_t k = 0; k < c.walls.size(); ++k) testing::addWall(s, "w" + std::to_string(k), rigid, c.walls[k]);
  testing::addParticles(s, {testing::particle(c.x0, c.v0, R, ball)});
  return s;
}

Measured measure(const Case& c) {
  const Law law = lawOf(c.law);
  parallel::Context context;
  run::Simulation sim(sceneOf(c), context, {.quiet = true});
  sim.executeStage(0);
  sim.advanceSteps(0);  // forces at the start
  auto& w = sim.world();
  EXPECT_NEAR(w.store.mass(0), mass, 1e-12 * mass);
  Measured m;
  double largestForce = 0, worstForceDifference = 0;
  std::vector<char> touching(c.walls.size(), 0), wasTouching(c.walls.size(), 0);
  std::vector<double> overlap(c.walls.size(), 0), previousOverlap(c.walls.size(), 0);
  int traced = 0;
  auto energyNow = [&](std::int64_t step) {
    const Vec3& x = w.store.position[0];
    const Vec3& v = w.store.velocity[0];
    double e = 0.5 * mass * v.squaredNorm() + (c.gravity ? mass * g * x.z() : 0.0);
    const auto forces = w.wallForces();
    std::vector<Distance> d;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& wall : c.walls) {
      d.push_back(polygonDistance(wall, x));
      nearest = std::min(nearest, d.back().d);
    }
    int reported = 0, offFace = 0;
    for (std::size_t k = 0; k < c.walls.size(); ++k) {
      const double f = forces[k].norm();
      overlap[k] = R - d[k].d;
      touching[k] = f != 0.0;
      if (c.trace && step > 0 && touching[k] != wasTouching[k] && traced++ < 12)
        std::printf("[ trace    ]   step %lld: wall %zu contact %s at overlap %.3e m (%s), x = %.4e m\n",
                    static_cast<long long>(step), k, touching[k] ? "starts" : "ends",
                    touching[k] ? overlap[k] : previousOverlap[k], d[k].face ? "face" : "edge or vertex", x.x());
      if (!touching[k]) continue;
      ++reported;
      offFace += !d[k].face;
      e += law.energy(overlap[k]);
      largestForce = std::max(largestForce, f);
      worstForceDifference = std::max(worstForceDifference, std::abs(f - law.force(overlap[k])));
      m.overlapExcess = std::max(m.overlapExcess, d[k].d - nearest);
      m.largestOverlap = std::max(m.largestOverlap, overlap[k]);
    }
    wasTouching = touching;
    previousOverlap = overlap;
    if (reported >= 2) {
      ++m.doubleSteps;
      m.doubleOffFace |= offFace > 0;
    }
    return e;
  };
  const double e0 = energyNow(0);
  double e = e0;
  Vec3 previous = Vec3::Zero();
  for (const auto& f : w.wallForces()) previous += f;
  m.forces.push_back(previous);
  for (std::int64_t n = 1; n <= c.steps; ++n) {
    sim.advanceSteps(1);
    if (w.store.size() != 1) {
      ADD_FAILURE() << "the sphere left the domain at step " << n;
      break;
    }
    e = energyNow(n);
    m.maxGain = std::max(m.maxGain, e - e0);
    m.maxLoss = std::max(m.maxLoss, e0 - e);
    m.maxContacts = std::max(m.maxContacts, w.contactCount);
    Vec3 total = Vec3::Zero();
    for (const auto& f : w.wallForces()) total += f;
    m.maxForce = std::max(m.maxForce, total.norm());
    const double jump = (total - previous).norm();
    if (c.near && c.near(w.store.position[0])) {
      m.jumpNear = std::max(m.jumpNear, jump);
      ++m.nearSteps;
    } else {
      m.jumpAway = std::max(m.jumpAway, jump);
      ++m.awaySteps;
    }
    previous = total;
    m.forces.push_back(total);
  }
  m.finalDrift = e - e0;
  m.forceError = largestForce > 0 ? worstForceDifference / largestForce : 0.0;
  // The stiffest linearised contact of the run: the stated one or that of the largest overlap reached.
  const double omega = std::max(c.omegaMax, law.omega(m.largestOverlap));
  m.tolerance = omega * c.dt * omega * c.dt * c.oscillationEnergy;
  m.position = w.store.position[0];
  m.velocity = w.store.velocity[0];
  return m;
}

void print(const Case& c, const Measured& m) {
  char jump[16] = "   n/a";
  if (c.near && m.jumpAway > 0) std::snprintf(jump, sizeof jump, "%6.3f", m.jumpNear / m.jumpAway);
  std::printf(
      "[ measured ] %-44s %-6s gain %8.2e loss %8.2e end %9.2e tol %8.2e J (%7.3f of tol) |"
      " contacts <= %lld (two on %lld steps) | jump near/away %s | force err %7.1e\n",
      c.name.c_str(), lawOf(c.law).name(), m.maxGain, m.maxLoss, m.finalDrift, m.tolerance,
      std::max(m.maxGain, m.maxLoss) / m.tolerance, static_cast<long long>(m.maxContacts),
      static_cast<long long>(m.doubleSteps), jump, m.forceError);
}

// ---- Floors --------------------------------------------------------------------------------------------

constexpr double half = 0.05;  // m, half the side of the square floors

Polygon square() { return {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}}; }

// Split along the diagonal y = x.
std::vector<Polygon> splitSquare() {
  return {{{-half, -half, 0}, {half, -half, 0}, {half, half, 0}},
          {{-half, -half, 0}, {half, half, 0}, {-half, half, 0}}};
}

// `count` triangles around the centre, their outer vertices on the square's boundary at equal angles.
std::vector<Polygon> fan(int count) {
  std::vector<Vec3> rim;
  for (int k = 0; k < count; ++k) {
    const double a = 2 * std::numbers::pi * k / count + std::numbers::pi / 4;
    const double c = std::cos(a), s = std::sin(a);
    const double scale = half / std::max(std::abs(c), std::abs(s));
    rim.emplace_back(scale * c, scale * s, 0);
  }
  std::vector<Polygon> walls;
  for (int k = 0; k < count; ++k) walls.push_back({Vec3::Zero(), rim[k], rim[(k + 1) % count]});
  return walls;
}

// A slide under gravity: starts pressed in by 1.5 ξ_g (so it oscillates about ξ_g, between about
// 0.6 ξ_g and 1.5 ξ_g, staying in contact) with velocity v along the floor; dt = t_c / 100 at 1.5 ξ_g.
Case slide(std::string name, NormalLaw lawKind, std::vector<Polygon> walls, const Vec3& x0, const Vec3& v,
           double duration) {
  const Law law = lawOf(lawKind);
  const double xiG = law.overlapFor(mass * g), xi0 = 1.5 * xiG;
  Case c;
  c.name = std::move(name);
  c.law = lawKind;
  c.walls = std::move(walls);
  c.x0 = x0 + Vec3(0, 0, R - xi0);
  c.v0 = v;
  c.gravity = true;
  c.omegaMax = law.omega(xi0);
  c.dt = std::numbers::pi / c.omegaMax / 100;
  c.steps = std::llround(duration / c.dt);
  c.oscillationEnergy = (mass * g * (R - xi0) + law.energy(xi0)) - (mass * g * (R - xiG) + law.energy(xiG));
  return c;
}

// A grazing impact without gravity at `angle` to the floor, speed v: the centre passes over `target` at the
// middle of the contact; dt = t_c / 100 at the normal speed.
Case graze(std::string name, NormalLaw lawKind, std::vector<Polygon> walls, const Vec3& target, const Vec3& direction,
           double angle, double v) {
  const Law law = lawOf(lawKind);
  const double vn = v * std::sin(angle), vt = v * std::cos(angle);
  const double tc = law.contactTime(vn);
  Case c;
  c.name = std::move(name);
  c.law = lawKind;
  c.walls = std::move(walls);
  c.gravity = false;
  c.dt = tc / 100;
  // Start 1e-9 m above the floor: it touches down half a contact time's travel before the target.
  const double gap = 1e-9;
  const Vec3 along = direction.normalized();
  const Vec3 velocity = vt * along + Vec3(0, 0, -vn);
  c.x0 = target + Vec3(0, 0, R + gap) - vt * (0.5 * tc + gap / vn) * along;
  c.v0 = velocity;
  c.steps = std::llround(1.5 * tc / c.dt);
  c.omegaMax = law.omega(law.impactOverlap(vn));
  c.oscillationEnergy = 0.5 * mass * vn * vn;
  return c;
}

void expectStable(const Case& c, const Measured& m, std::int64_t allowedContacts = 1) {
  SCOPED_TRACE(c.name + " " + lawOf(c.law).name());
  EXPECT_LE(m.maxGain, m.tolerance) << "energy gained";
  EXPECT_LE(m.maxLoss, m.tolerance) << "energy lost";
  EXPECT_LE(m.maxContacts, allowedContacts);
  EXPECT_GE(m.maxContacts, 1) << "the sphere must stay on the floor";
  EXPECT_LT(m.forceError, 1e-9) << "a reported force is not the law's force for that wall's overlap";
}

// Compares a run with the same run on the plain square: the largest step-to-step force change within
// the run over the largest in the reference ("away from any edge").
double jumpRatio(const Measured& m, const Measured& reference) {
  return std::max(m.jumpNear, m.jumpAway) / std::max(reference.jumpNear, reference.jumpAway);
}

double largestForceDifference(const Measured& a, const Measured& b) {
  double worst = 0;
  for (std::size_t n = 0; n < std::min(a.forces.size(), b.forces.size()); ++n)
    worst = std::max(worst, (a.forces[n] - b.forces[n]).norm());
  return worst;
}

constexpr NormalLaw laws[] = {NormalLaw::Hertz, NormalLaw::Linear};
constexpr double speed = 0.1;  // m/s, sliding speed (v² / (g R) = 0.1: no take-off over the convex kink)
const double degree = std::numbers::pi / 180;

// Regression (findWallTouches, include/silodem/contact/kernels.hpp): beside the shared edge of two
// coplanar walls, over the later one at an in-plane distance y, the two nearest points lie at d and
// √(d² + y²), a tie within the tolerance (1e-9 r) while y < √(2 d tol), 4.5e-7 m here. The rule once
// kept both there (the face contact and the other wall's edge contact): twice the force, energy gained
// on every slide whose steps landed in that band. Now a tie drops the contact whose point lies on the
// other wall, and falls back to the list order only when each lies on the other.
//
// The reproducer: a sphere at rest pressed 1e-5 m into the split square at offsets y from the diagonal,
// over the later triangle (y > 0) and the earlier one (y < 0). Stable: one contact, with the law's force
// for 1e-5 m (to 1e-9), at every offset.
TEST(GrazingEdge, OneContactJustBesideTheSharedEdge) {
  for (NormalLaw lawKind : laws) {
    const Law law = lawOf(lawKind);
    for (double y : {-1e-7, 0.0, 1e-12, 1e-10, 1e-9, 1e-8, 1e-7, 4e-7, 5e-7, 1e-6}) {
      Case c;
      c.name = "beside the edge";
      c.law = lawKind;
      c.walls = splitSquare();
      c.gravity = false;
      c.dt = 1e-6;
      c.x0 = Vec3(0.01, 0.01, R - 1e-5) + y * Vec3(-1, 1, 0).normalized();
      parallel::Context context;
      run::Simulation sim(sceneOf(c), context, {.quiet = true});
      sim.executeStage(0);
      sim.advanceSteps(0);
      Vec3 total = Vec3::Zero();
      for (const auto& f : sim.world().wallForces()) total += f;
      std::printf("[ measured ] %-6s y = %8.1e m: %lld contacts, |F| / F(1e-5 m) = %.6f\n", law.name(), y,
                  static_cast<long long>(sim.world().contactCount), total.norm() / law.force(1e-5));
      EXPECT_EQ(sim.world().contactCount, 1) << law.name() << ", y = " << y;
      EXPECT_NEAR(total.norm() / law.force(1e-5), 1.0, 1e-9) << law.name() << ", y = " << y;
    }
  }
}

// 1. Across and along the shared edge of two coplanar triangles (a square split along y = x): straight
// across (45 degrees to the edge) and 2 degrees off the edge, so that the centre crosses it by 1e-7 m a
// step. Stable: |E(n) - E(0)| <= (ω_max dt)² E_osc (see the top; no gain, no loss); at most one contact
// on every step; every reported force equal to the law's force for that wall's overlap to 1e-9 of the
// largest force, and that overlap the nearest wall's (to 1e-12 m); no force jump: the largest
// |F(n) - F(n-1)| of the run at most 1.5 times the largest of the same run on the unsplit square (the same
// motion away from any edge), and F(n) the unsplit square's to 1e-9 of the largest force.
struct SlidePath {
  const char* name;
  Vec3 start, velocity;
};

void slideAndCompare(const Case& c) {
  Case plain = c;
  plain.walls = {square()};
  const Measured m = measure(c), reference = measure(plain);
  print(c, m);
  const double ratio = jumpRatio(m, reference), difference = largestForceDifference(m, reference);
  std::printf("[ measured ]   vs unsplit square: jump ratio %.6f, largest |F - F_square| %.2e of Fmax\n", ratio,
              difference / reference.maxForce);
  expectStable(c, m);
  EXPECT_LT(m.overlapExcess, 1e-12);
  EXPECT_LE(ratio, 1.5);
  EXPECT_LT(difference, 1e-9 * reference.maxForce);
}

TEST(GrazingEdge, SlidingOverTheSharedEdgeOfTwoTriangles) {
  const double off = 45 * degree - 2 * degree;
  const SlidePath paths[] = {
      {"edge: across it (45 deg)", Vec3(-0.02, 0.0, 0), Vec3(speed, 0, 0)},
      {"edge: 2 deg off it", Vec3(-0.02, -0.0195, 0), speed * Vec3(std::cos(off), std::sin(off), 0)},
  };
  for (NormalLaw law : laws)
    for (const SlidePath& p : paths) slideAndCompare(slide(p.name, law, splitSquare(), p.start, p.velocity, 0.4));
}

// 1a. Exactly along the shared edge (x = y on every step, so both triangles' nearest points are the same
// edge point: an exact tie, which the list order breaks). Stable: as in 1.
TEST(GrazingEdge, SlidingExactlyAlongTheSharedEdge) {
  for (NormalLaw law : laws)
    slideAndCompare(slide("edge: exactly along it", law, splitSquare(), Vec3(-0.02, -0.02, 0),
                          speed * Vec3(1, 1, 0).normalized(), 0.4));
}

// 1b. Grazing impacts (no gravity, 5 degrees to the floor, 0.1 m/s) whose contact is centred on the
// shared edge, in three directions. Stable: as in 1, with E_osc = ½ m v_n²; and the rebound the plain
// square's: final velocity within 1e-9 v of it, step-to-step force change at most 1.5 times the plain
// square's.
void grazeAndCompare(const Case& c) {
  Case plain = c;
  plain.walls = {square()};
  const Measured m = measure(c), reference = measure(plain);
  print(c, m);
  const double ratio = jumpRatio(m, reference);
  std::printf("[ measured ]   vs unsplit square: jump ratio %.6f, |v - v_square| / v %.2e\n", ratio,
              (m.velocity - reference.velocity).norm() / speed);
  expectStable(c, m);
  EXPECT_LE(ratio, 1.5);
  EXPECT_LT((m.velocity - reference.velocity).norm(), 1e-9 * speed);
  EXPECT_GT(m.velocity.z(), 0) << "the sphere must have rebounded";
}

TEST(GrazingEdge, GrazingImpactOnTheSharedEdge) {
  for (NormalLaw law : laws)
    for (const Vec3& direction : {Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(1, 0.9, 0)}) {
      char name[64];
      std::snprintf(name, sizeof name, "edge: graze towards (%.1f, %.1f)", direction.x(), direction.y());
      grazeAndCompare(graze(name, law, splitSquare(), Vec3(0.01, 0.01, 0), direction, 5 * degree, speed));
    }
}

// 2. Over the centre of a fan of 4 and of 8 triangles (the vertex they all share): through it along x,
// at 30 degrees, 1e-4 m beside it, and along the diagonal (edges of both fans). Stable: as in 1 (the old
// rule gave up to 3 contacts at once near the vertex).
TEST(GrazingVertex, SlidingOverTheVertexOfAFan) {
  const double a = 30 * degree;
  const Vec3 along(std::cos(a), std::sin(a), 0), aside(-std::sin(a), std::cos(a), 0);
  const SlidePath paths[] = {
      {"through the vertex along x", Vec3(-0.02, 0, 0), Vec3(speed, 0, 0)},
      {"through the vertex at 30 deg", -0.02 * along, speed * along},
      {"1e-4 m beside the vertex at 30 deg", -0.02 * along + 1e-4 * aside, speed * along},
      {"through the vertex along the diagonal", Vec3(-0.02, -0.02, 0), speed * Vec3(1, 1, 0).normalized()},
  };
  for (NormalLaw law : laws)
    for (int count : {4, 8})
      for (const SlidePath& p : paths)
        slideAndCompare(
            slide("fan of " + std::to_string(count) + ": " + p.name, law, fan(count), p.start, p.velocity, 0.4));
}

// 2b. Grazing impacts (no gravity, 5 degrees) centred on the fan's vertex. Stable: as in 1b.
TEST(GrazingVertex, GrazingImpactOnTheVertexOfAFan) {
  for (NormalLaw law : laws)
    for (int count : {4, 8})
      for (const Vec3& direction : {Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(1, 0.3, 0)}) {
        char name[64];
        std::snprintf(name, sizeof name, "fan of %d: graze towards (%.1f, %.1f)", count, direction.x(), direction.y());
        grazeAndCompare(graze(name, law, fan(count), Vec3::Zero(), direction, 5 * degree, speed));
      }
}

// ---- Kinks ---------------------------------------------------------------------------------------------

// A floor for x <= 0 and a ramp for x >= 0 meeting it along the y axis, rising (concave kink) or falling
// (convex kink) at `angle`.
std::vector<Polygon> kink(double angle, bool concave) {
  const double length = 0.1, w = 0.05;
  const double c = length * std::cos(angle), s = (concave ? 1 : -1) * length * std::sin(angle);
  return {{{-length, -w, 0}, {0, -w, 0}, {0, w, 0}, {-length, w, 0}}, {{0, -w, 0}, {c, -w, s}, {c, w, s}, {0, w, 0}}};
}

// Near the kink: between the two walls' normals through the edge (the centres whose nearest point is
// the edge itself), widened by 1 mm (twice the contact radius) on each side.
std::function<bool(const Vec3&)> nearKink(double angle, bool concave) {
  const double reach = R * std::sin(angle) * (concave ? -1 : 1), margin = 1e-3;
  return
      [=](const Vec3& x) { return x.x() >= std::min(0.0, reach) - margin && x.x() <= std::max(0.0, reach) + margin; };
}

// Slides towards the kink's edge (the y axis) at `crossing` to it: 90 degrees straight across, or a
// shallow 5 degrees, which moves the centre across the edge by only 3e-7 m a step.
Case kinkSlide(NormalLaw law, double angle, bool concave, double crossing, double x0, double duration) {
  const Vec3 v = speed * Vec3(std::sin(crossing), std::cos(crossing), 0);
  Case c = slide(std::string(concave ? "concave" : "convex") + " kink " + std::to_string(std::lround(angle / degree)) +
                     " deg, crossing at " + std::to_string(std::lround(crossing / degree)) + " deg",
                 law, kink(angle, concave), Vec3(x0, crossing < 45 * degree ? -0.03 : 0.0, 0), v, duration);
  c.near = nearKink(angle, concave);
  if (concave) {
    // The ramp is a second impact, at the normal speed v_x sin(angle): its energy joins E_osc, and dt is
    // also t_c / 100 of that impact.
    const Law model = lawOf(law);
    const double vn = v.x() * std::sin(angle);
    c.dt = std::min(c.dt, model.contactTime(vn) / 100);
    c.steps = std::llround(duration / c.dt);
    c.oscillationEnergy += 0.5 * mass * vn * vn;
    c.omegaMax = std::max(c.omegaMax, model.omega(model.overlapFor(mass * g) + model.impactOverlap(vn)));
  }
  return c;
}

// 3a. Over a convex kink at 10 and at 1 degrees (floor to a falling ramp), straight across the edge.
// Stable: energy as in 1; at most one contact on every step (the edge is shared); reported forces the
// law's for the nearest wall's overlap (to 1e-9 of the largest force, that overlap within 1e-12 m of the
// nearest wall's); no force jump: the largest |F(n) - F(n-1)| near the edge at most 1.5 times the largest
// away from it in the same run (the slide's own normal oscillation, about 0.6 to 1.8 m g, sets that
// scale; a force appearing or vanishing at the edge would be some 40 times it).
// These crossings step over the 4.5e-7 m tie band beside the edge (see the regression note above) in
// steps of 1.7e-6 m (10 degrees) or 3e-6 m (1 degree); 3a' crosses it slowly enough to land in it.
void convexKink(double crossing, double x0) {
  for (NormalLaw law : laws)
    for (double angle : {10 * degree, 1 * degree}) {
      const Case c = kinkSlide(law, angle, false, crossing, x0, 0.4);
      const Measured m = measure(c);
      print(c, m);
      expectStable(c, m);
      EXPECT_LT(m.overlapExcess, 1e-12);
      ASSERT_GT(m.nearSteps, 100);
      ASSERT_GT(m.awaySteps, 100);
      EXPECT_LE(m.jumpNear, 1.5 * m.jumpAway);
      EXPECT_GT(m.position.x(), 0.002) << "the sphere must have crossed onto the ramp";
    }
}

TEST(GrazingKink, SlidingStraightOverAConvexKink) { convexKink(90 * degree, -0.02); }

// 3a'. The same at 5 degrees to the edge: the centre crosses the ramp's normal through the edge by
// ~3e-7 m a step (1 degree kink), inside the tie band. Stable: as in 3a (the old rule gave two contacts,
// floor edge and ramp face, on 1 or 2 steps: energy gained 5000 times the tolerance).
TEST(GrazingKink, SlidingObliquelyOverAConvexKink) { convexKink(5 * degree, -0.0015); }

// 3b. Into a concave kink at 10 degrees (floor to a rising ramp), straight across and at 5 degrees to the
// edge: the sphere climbs the ramp, slides back and recrosses the kink. Near the kink it touches both
// walls at once, legitimately: then both contacts must be face contacts and each force the law's force
// for its own wall's overlap (to 1e-9 of the largest force). Stable: energy as in 1, with the ramp impact
// in E_osc (see kinkSlide); at most two contacts. The force-jump ratio is only reported: the ramp is an
// impact, whose force rises faster than the slide's oscillation.
TEST(GrazingKink, SlidingIntoAConcaveKink) {
  for (NormalLaw law : laws)
    for (double crossing : {90 * degree, 5 * degree}) {
      const Case c = crossing > 45 * degree ? kinkSlide(law, 10 * degree, true, crossing, -0.01, 0.3)
                                            : kinkSlide(law, 10 * degree, true, crossing, -0.002, 0.6);
      const Measured m = measure(c);
      print(c, m);
      expectStable(c, m, 2);
      EXPECT_GT(m.doubleSteps, 0) << "the sphere should touch floor and ramp at once in the corner";
      EXPECT_FALSE(m.doubleOffFace) << "two contacts at once must be two face contacts";
      EXPECT_LT(m.position.x(), -0.001) << "the sphere must have come back off the ramp";
    }
}

// At a concave kink a contact whose point, on the shared edge, lies on the other, nearer wall is a real
// one: the sphere cuts into its wall there. Floor (x <= 0) and ramp rising at angle a: with the centre
// over the floor, beyond the ramp's normal through the edge, the ramp's nearest point is the edge, at
// distance |c| < R once the sphere is pressed in deeper than about R (1 - cos a). Were it dropped (the
// rule at flat seams and convex edges, where both nearest points are one contact), the ramp contact would
// start only when the centre crosses the ramp's normal, at the overlap it already had, and the force
// would step (findWallTouches keeps it: the ramp rises above the floor's plane).
//
// 3c. Into a gently concave kink, 1 degree: R (1 - cos 1°) = 1.5e-6 m, less than the slide's overlap
// (1.2 to 2.6e-5 m), so the edge contact occurs. Stable: as in 3b (energy, at most two contacts), and the
// force continuous: its largest change from step to step near the kink shrinks with dt, and is within
// 2.5 times that away from it (measured 1.9: in the corner two contacts stiffen the sphere's support;
// before the fix: energy gained 1e-6 J, 2700 to 5200 times the tolerance; force jumps 29 to 35 times).
TEST(GrazingKink, SlidingIntoAGentleConcaveKink) {
  for (NormalLaw law : laws) {
    Case c = kinkSlide(law, 1 * degree, true, 90 * degree, -0.01, 1.5);
    c.trace = true;
    const Measured m = measure(c);
    print(c, m);
    expectStable(c, m, 2);
    std::printf("[ measured ]   force jump near the kink / away: %.3f\n", m.jumpNear / m.jumpAway);
    // Continuous: a step in the force would stay the same size at a finer step; a continuous force's
    // change from one step to the next shrinks with dt. At dt/4 the largest change near the kink must
    // at least halve (it falls about 4 times).
    Case fine = c;
    fine.dt = c.dt / 4;
    fine.steps = 4 * c.steps;
    fine.trace = false;
    const Measured f = measure(fine);
    std::printf("[ measured ]   largest force change near the kink at dt/4 / at dt: %.3f\n", f.jumpNear / m.jumpNear);
    EXPECT_LT(f.jumpNear, 0.5 * m.jumpNear);
    EXPECT_LE(m.jumpNear, 2.5 * m.jumpAway) << "squeezed into the corner, two contacts stiffen it, no more";
    EXPECT_LT(m.position.x(), -0.002) << "the sphere must have come back off the ramp";
  }
}

}  // namespace
}  // namespace silodem
