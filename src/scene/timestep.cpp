#include "silodem/scene/timestep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "silodem/core/sphere.hpp"
#include "format.hpp"
#include "silodem/scene/particle_kinds.hpp"

namespace silodem::scene {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Below this the Hertz time grows without bound (t_c ~ v^-1/5); resting packings still collide this fast.
constexpr double kSpeedFloor = 0.01;  // m/s

struct Sphere {
  double mass = 0.0;    // kg
  double radius = 0.0;  // m
};

// Hertz impact duration of two elastic spheres, Johnson (1985) Contact Mechanics §11.4:
// t_c = 2.868 (m*² / (R* E*² v))^(1/5), constant as in /work/shared/reference/validation.md "Hertz, elastic".
double hertzContactTime(double mStar, double rStar, double eStar, double v) {
  return 2.868 * std::pow(mStar * mStar / (rStar * eStar * eStar * v), 0.2);
}

// Rayleigh step: the time a Rayleigh surface wave needs to cross a sphere,
// t_R = π R sqrt(ρ/G) / (0.1631 ν + 0.8766), G = E / (2(1+ν)) (validation.md "Time step").
double rayleighStep(const Material& m, double radius) {
  const double shear = m.youngsModulus / (2 * (1 + m.poissonRatio));
  return std::numbers::pi * radius * std::sqrt(m.density / shear) / (0.1631 * m.poissonRatio + 0.8766);
}

}  // namespace

TimeStepEstimate estimateTimeStep(const Scene& scene) {
  TimeStepEstimate est;
  const std::size_t nm = scene.materials.size();
  std::vector<double> smallestRadius(nm, kInf);
  auto noteRadius = [&](int material, double r) {
    if (material >= 0 && static_cast<std::size_t>(material) < nm)
      smallestRadius[material] = std::min(smallestRadius[material], r);
  };

  // Characteristic speed: the fastest created particle, a free fall across the domain, or the floor, plus
  // the fastest wall.
  double speed = kSpeedFloor;
  const Vec3& g = scene.simulation.gravity;
  if (g.norm() > 0) {
    const double height = std::abs(g.dot(scene.simulation.domain.max - scene.simulation.domain.min)) / g.norm();
    speed = std::max(speed, std::sqrt(2 * g.norm() * height));
  }
  forEachParticleKind(scene, [&](const ParticleKind& kind) {
    speed = std::max(speed, kind.speed);
    noteRadius(kind.material, kind.radiusMin);
  });
  // A moving wall meets particles at its own speed on top of theirs.
  double fastestWall = 0.0;
  for (const auto& m : scene.motions) fastestWall = std::max(fastestWall, m.fastestPoint);
  speed += fastestWall;
  est.characteristicSpeed = speed;

  std::vector<bool> wallMaterial(nm, false);
  for (const auto& w : scene.walls)
    if (w.material >= 0 && static_cast<std::size_t>(w.material) < nm) wallMaterial[w.material] = true;

  auto sphereOf = [&](int material) {
    const double r = smallestRadius[material];
    return Sphere{sphereMass(scene.materials[material].density, r), r};
  };

  est.contactTime = kInf;
  est.stabilityLimit = kInf;
  est.denseLimit = kInf;
  est.rayleighStep = kInf;
  est.limitingContact = est.denseLimitingContact = "no particle contacts";
  const std::string speedText = detail::formatNumber(speed) + " m/s";

  // A spring of stiffness k (N/m) and damping c (kg/s) on the mass m: its bound alone and in a dense
  // packing (timestep.hpp).
  auto note = [&](double k, double c, double m, const std::string& what) {
    const double zeta = c / (2 * std::sqrt(k * m));
    const double alone = stableFrequencyStep(zeta) / std::sqrt(k / m);
    const double dense =
        stableFrequencyStep(std::sqrt(denseStiffening) * zeta) / std::sqrt(denseStiffening * k / m);
    const std::string spring = what + " (k = " + detail::formatNumber(k) + " N/m, damping ratio " +
                               detail::formatNumber(zeta, 2) + ")";
    if (alone < est.stabilityLimit) {
      est.stabilityLimit = alone;
      est.limitingContact = "one contact: " + spring;
    }
    if (dense < est.denseLimit) {
      est.denseLimit = dense;
      est.denseLimitingContact = "a dense packing: " + spring + " with its fastest mode " +
                                 detail::formatNumber(std::sqrt(denseStiffening), 2) + " times faster";
    }
  };

  // One contact that can occur: reduced mass and radius of the pair, E* of the two materials.
  auto consider = [&](const Contact& c, double mStar, double rStar, bool wall, const std::string& what) {
    double normalStiffness = 0.0;  // N/m, dF/dξ as the bound takes it
    if (c.normal == NormalLaw::Linear) {
      normalStiffness = c.normalStiffness;
      // Damped spring: ω = sqrt(ω0² - (γ/2m*)²), t_c = π/ω.
      const double omega0 = std::sqrt(c.normalStiffness / mStar);
      const double beta = c.normalDamping / (2 * mStar);
      const double omega2 = omega0 * omega0 - beta * beta;
      est.contactTime = std::min(est.contactTime, omega2 > 0 ? std::numbers::pi / std::sqrt(omega2) : std::numbers::pi / omega0);
      note(c.normalStiffness, c.normalDamping, mStar, "the linear normal spring of " + what);
    } else {
      // Linearised at the largest overlap of an elastic impact at the characteristic speed,
      // ξ = (5 m* v² / (4 kn))^(2/5) (validation.md "Hertz, elastic"); damping only lowers it.
      const double eStar = effectiveModulus(scene.materials[c.materialA], scene.materials[c.materialB]);
      est.contactTime = std::min(est.contactTime, hertzContactTime(mStar, rStar, eStar, speed));
      const double kn = 4.0 / 3.0 * eStar * std::sqrt(rStar);
      const double overlap = std::pow(5 * mStar * speed * speed / (4 * kn), 0.4);
      const double damping = c.normal == NormalLaw::Hkk ? c.normalDamping * std::sqrt(overlap) : 0.0;
      normalStiffness = 1.5 * kn * std::sqrt(overlap);
      note(normalStiffness, damping, mStar,
           "the " + std::string(c.normal == NormalLaw::Hkk ? "hkk" : "hertz") + " normal contact of " + what + " at " +
               speedText);
    }
    // The tangential spring acts on the tangential mass 2/7 m* (validation.md "Tangential time scale").
    if (c.tangential == TangentialLaw::Cundall && c.tangentialStiffness > 0)
      note(c.tangentialStiffness, c.tangentialDamping, 2.0 / 7.0 * mStar,
           "the tangential spring (mass 2/7 m*) of " + what);
    // The epsd rolling spring k_r = 2.25 k_n μr² R*² on the moments of inertia about the contact point in
    // series, I_r = 7/5 m R² for one sphere (laws.hpp); its dashpot at η_r of critical.
    if (c.tangential == TangentialLaw::Cundall && c.rollingFriction > 0 && c.rollingModel == RollingModel::Epsd) {
      const double kr = 2.25 * normalStiffness * c.rollingFriction * c.rollingFriction * rStar * rStar;
      const double inertia = 1.4 * mStar * rStar * rStar * (wall ? 1.0 : 4.0);
      note(kr, c.rollingDamping * 2 * std::sqrt(kr * inertia), inertia, "the rolling spring (epsd) of " + what);
    }
  };

  for (const auto& c : scene.contacts) {
    if (c.materialA < 0 || c.materialB < 0 || static_cast<std::size_t>(c.materialA) >= nm ||
        static_cast<std::size_t>(c.materialB) >= nm)
      continue;
    const bool particleA = std::isfinite(smallestRadius[c.materialA]);
    const bool particleB = std::isfinite(smallestRadius[c.materialB]);
    const std::string& nameA = scene.materials[c.materialA].name;
    const std::string& nameB = scene.materials[c.materialB].name;
    if (particleA && particleB) {
      // The smallest spheres of each material against each other; R* = r1 r2/(r1+r2), m* likewise.
      const Sphere a = sphereOf(c.materialA), b = sphereOf(c.materialB);
      consider(c, a.mass * b.mass / (a.mass + b.mass), a.radius * b.radius / (a.radius + b.radius), false,
               nameA + "–" + nameB);
    }
    // A wall is immovable: m* = m, R* = r.
    if (particleA && wallMaterial[c.materialB]) {
      const Sphere a = sphereOf(c.materialA);
      consider(c, a.mass, a.radius, true, nameA + " on a " + nameB + " wall");
    }
    if (particleB && wallMaterial[c.materialA] && c.materialA != c.materialB) {
      const Sphere b = sphereOf(c.materialB);
      consider(c, b.mass, b.radius, true, nameB + " on a " + nameA + " wall");
    }
  }

  for (std::size_t m = 0; m < nm; ++m)
    if (std::isfinite(smallestRadius[m]))
      est.rayleighStep = std::min(est.rayleighStep, rayleighStep(scene.materials[m], smallestRadius[m]));
  return est;
}

}  // namespace silodem::scene
