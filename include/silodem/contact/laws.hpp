#pragma once
// Contact laws as compositions of small parts, chosen once per scene (see compositions.hpp).
// Each part states at compile time what it needs; the kernels use `if constexpr` on those traits, so a
// scene pays for no effect it does not call for.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <type_traits>

#include "silodem/core/vec3.hpp"
#include "silodem/core/wide.hpp"

namespace silodem::contact {

// Parameters of one pair of materials, resolved at set-up.
struct PairParams {
  double stiffness = 0.0;            // hertz, hkk: 4/3 E* [Pa] (kn = stiffness √R*); linear: kn [N/m]
  double normalDamping = 0.0;        // hkk: γn [kg m^-1/2 s^-1]; linear: γn [kg/s]
  double tangentialStiffness = 0.0;  // kt [N/m]
  double tangentialDamping = 0.0;    // γt [kg/s]
  double friction = 0.0;             // μ
  double rollingFriction = 0.0;      // μr, rolling resistance torque μr R* Fn
  double rollingDamping = 0.0;       // η_r, the rolling dashpot's ratio to critical (epsd)
};

// A history vector (a spring) turned into the tangent plane of `normal`, keeping its length (as in
// LIGGGHTS' tangential history model): by a small angle per step the length is restored by the series
// 1/√(1-x) ≈ 1 + x/2 (error x², below round-off for x < 1e-8); larger turns take the exact square root.
template <class V>
inline V turnedIntoPlane(const V& spring, const V& normal) {
  using T = std::remove_cvref_t<decltype(spring.dot(normal))>;
  using std::sqrt;
  const T along = spring.dot(normal);
  const T length2 = spring.squaredNorm();
  V turned = spring - along * normal;
  const auto turning = along != 0.0;
  if (anyOf(turning)) {
    const T x = along * along / length2;
    const auto series = x < 1e-8;
    T factor = 1.0 + 0.5 * x;
    if (!allOf(series | !turning)) {
      // A spring along the normal (rounding in the slip can leave one) has no tangential part to keep.
      const T turned2 = turned.squaredNorm();
      factor = select(series, factor, select(turned2 > 0.0, T(sqrt(length2 / turned2)), T(0.0)));
    }
    turned = select(turning, V(turned * factor), turned);
  }
  return turned;
}

// Normal parts: the magnitude of the repulsive normal force, never attractive. `stiffness` is the pair's
// kn from pairStiffness (formed at each evaluation from the radii: one square root over eight pairs
// costs less than reading 8 bytes kept per candidate pair); overlapRate = dξ/dt > 0 while approaching.
template <class T>
concept NormalPart = requires(const PairParams& p, double kn, double overlap, double overlapRate,
                              double reducedRadius) {
  { T::pairStiffness(p, reducedRadius) } -> std::same_as<double>;
  { T::stiffnessOfRoot(p, reducedRadius) } -> std::same_as<double>;  // given √R* (one for many pairs)
  { T::force(p, kn, overlap, overlapRate) } -> std::same_as<double>;
};

// Hertz–Kuwabara–Kono: F = kn ξ^{3/2} + γn ξ^{1/2} ξ̇ (Kuwabara & Kono 1987; Brilliantov et al. 1996),
// kn = 4/3 E* √R* (Hertz 1882; Johnson, Contact Mechanics, 1985, eq. 4.23).
struct HkkNormal {
  static constexpr const char* name = "hkk";
  template <class P, class T>
  static T pairStiffness(const P& p, T reducedRadius) {
    using std::sqrt;
    return stiffnessOfRoot(p, T(sqrt(reducedRadius)));
  }
  template <class P, class T>
  static T stiffnessOfRoot(const P& p, T rootReducedRadius) {
    return p.stiffness * rootReducedRadius;
  }
  template <class P, class T>
  static T force(const P& p, T kn, T overlap, T overlapRate) {
    using std::max, std::sqrt;
    return max(T(0.0), sqrt(overlap) * (kn * overlap + p.normalDamping * overlapRate));
  }
  static double tangentStiffness(double kn, double overlap) { return 1.5 * kn * std::sqrt(overlap); }  // dF/dξ
};

// Hertz (1882): F = kn ξ^{3/2}, elastic.
struct HertzNormal {
  static constexpr const char* name = "hertz";
  template <class P, class T>
  static T pairStiffness(const P& p, T reducedRadius) {
    using std::sqrt;
    return stiffnessOfRoot(p, T(sqrt(reducedRadius)));
  }
  template <class P, class T>
  static T stiffnessOfRoot(const P& p, T rootReducedRadius) {
    return p.stiffness * rootReducedRadius;
  }
  template <class P, class T>
  static T force(const P&, T kn, T overlap, T) {
    using std::sqrt;
    return kn * sqrt(overlap) * overlap;
  }
  static double tangentStiffness(double kn, double overlap) { return 1.5 * kn * std::sqrt(overlap); }
};

// Linear spring–dashpot (Cundall & Strack 1979): F = kn ξ + γn ξ̇, clipped at 0.
struct LinearNormal {
  static constexpr const char* name = "linear";
  template <class P, class T>
  static T pairStiffness(const P& p, T) {
    return p.stiffness;
  }
  template <class P, class T>
  static T stiffnessOfRoot(const P& p, T) {
    return p.stiffness;
  }
  template <class P, class T>
  static T force(const P& p, T kn, T overlap, T overlapRate) {
    using std::max;
    return max(T(0.0), kn * overlap + p.normalDamping * overlapRate);
  }
  static double tangentStiffness(double kn, double) { return kn; }
};

// Tangential parts. `slip` is the tangential velocity of the partner relative to this body at the
// contact point; the returned force acts on this body.
template <class T>
concept TangentialPart = requires {
  { T::hasHistory } -> std::convertible_to<bool>;
  { T::needsRotation } -> std::convertible_to<bool>;
};

struct NoTangential {
  static constexpr const char* name = "none";
  static constexpr bool hasHistory = false;
  static constexpr bool needsRotation = false;
};

// Cundall & Strack (1979) spring with viscous damping and a Coulomb cap. The spring ζ holds the
// tangential displacement since first touch; each step it is first turned into the current tangent
// plane (turnedIntoPlane), then advanced by slip·dt. When |kt ζ + γt vt| exceeds μ Fn the force is
// scaled to μ Fn and ζ cut back to match.
struct CundallTangential {
  static constexpr const char* name = "cundall";
  static constexpr bool hasHistory = true;
  static constexpr bool needsRotation = true;

  // One contact (P PairParams, V Vec3, T double) or eight (wide::Params, WideVec3, Wide).
  template <class P, class V, class T>
  static V force(const P& p, const V& normal, const V& slip, T normalForce, double springDt, V& spring) {
    using std::sqrt;
    spring = turnedIntoPlane(spring, normal) + slip * springDt;
    V f = p.tangentialStiffness * spring + p.tangentialDamping * slip;
    const T limit = p.friction * normalForce;
    const T f2 = f.squaredNorm();
    const auto sliding = f2 > limit * limit;
    if (anyOf(sliding)) {
      f = select(sliding, V(f * T(limit / sqrt(f2))), f);
      spring = select(sliding, V((f - p.tangentialDamping * slip) / p.tangentialStiffness), spring);
    }
    return f;
  }
};

// Rolling parts: a torque against each particle's own spin (onOwnSpin), or between the two bodies of
// a contact (betweenBodies, with a history of its own).
struct NoRolling {
  static constexpr const char* name = "";
  static constexpr bool active = false;
  static constexpr bool onOwnSpin = false;
  static constexpr bool betweenBodies = false;
};

// Rolling resistance as static and kinetic friction on a particle's spin (the torque opposes the
// particle's own spin, as EDEM's standard rolling friction does): each contact can resist with up to
// μr R* Fn. If the capacity suffices, the particle's spin stops at the next half step (a sphere on a
// slope with tan θ <= μr stays put, no rocking); otherwise the full capacity acts against the spin
// (a rolling sphere slows at 5/7 μr g).
struct SpinFrictionRolling {
  static constexpr const char* name = "+rolling";
  static constexpr bool active = true;
  static constexpr bool onOwnSpin = true;
  static constexpr bool betweenBodies = false;
  template <class P, class T>
  static T capacity(const P& p, T reducedRadius, T normalForce) {
    return p.rollingFriction * reducedRadius * normalForce;
  }
  // `spin` ω at the half step, `torque` the other torques, `spinPerTorque` dt / I.
  static Vec3 torque(const Vec3& spin, const Vec3& torque, double capacity, double spinPerTorque) {
    if (capacity == 0.0) return Vec3::Zero();  // no contact: what the rest gives (a zero), without its divisions
    const Vec3 stopping = -(spin / spinPerTorque + torque);
    const double needed2 = stopping.squaredNorm();
    if (needed2 <= capacity * capacity) return stopping;
    const Vec3 coming = spin + spinPerTorque * torque;  // the spin without resistance
    const double coming2 = coming.squaredNorm();
    if (!(coming2 > 0.0)) return Vec3::Zero();
    return coming * (-capacity / std::sqrt(coming2));
  }
};

// Rolling resistance between the two bodies of a contact: the elastic–plastic spring–dashpot of Ai,
// Chen, Rotter & Ooi (2011, Powder Technol. 206:269, model type C; LIGGGHTS's epsd, MercuryDPM's rolling
// spring). A rolling spring M (N m), kept for the contact's life and turned into the tangent plane each
// step, grows by −k_r Δθ with the relative rolling rotation Δθ = ω_r dt, ω_r the relative spin ω_A − ω_B
// less its twist about the normal; it is capped at μr R* Fn (rolling plastically, then without the
// dashpot, Ai et al.'s f = 0); below the cap the dashpot adds −C_r ω_r. k_r = 2.25 k_n μr² R*² (their
// eq. 16, Iwashita & Oda 1998) with k_n the normal stiffness dF/dξ at the overlap, and
// C_r = η_r 2√(I_r k_r), I_r the bodies' moments of inertia about the contact point in series
// (their eq. 20: [1/(I_A + m_A r_A²) + 1/(I_B + m_B r_B²)]⁻¹; a wall: the particle's alone). The torque
// acts on A and its opposite on B, so angular momentum is conserved.
struct EpsdRolling {
  static constexpr const char* name = "+epsd";
  static constexpr bool active = true;
  static constexpr bool onOwnSpin = false;
  static constexpr bool betweenBodies = true;
  static Vec3 torque(const PairParams& p, const Vec3& normal, const Vec3& relativeSpin, double normalStiffness,
                     double reducedRadius, double normalForce, double rollingInertia, double slipDuration,
                     Vec3& spring) {
    const Vec3 rolling = relativeSpin - relativeSpin.dot(normal) * normal;
    const double kr = 2.25 * normalStiffness * p.rollingFriction * p.rollingFriction * reducedRadius * reducedRadius;
    spring = turnedIntoPlane(spring, normal) - (kr * slipDuration) * rolling;
    const double limit = p.rollingFriction * reducedRadius * normalForce;
    const double m2 = spring.squaredNorm();
    if (m2 > limit * limit) {
      spring *= limit / std::sqrt(m2);
      return spring;
    }
    return spring - (p.rollingDamping * 2.0 * std::sqrt(rollingInertia * kr)) * rolling;
  }
};

template <class R>
concept RollingPart = requires {
  { R::active } -> std::convertible_to<bool>;
};

template <NormalPart N, TangentialPart T, RollingPart R = NoRolling>
struct Law {
  using Normal = N;
  using Tangential = T;
  using Rolling = R;
  static_assert(!R::active || T::needsRotation, "rolling resistance needs a tangential law that turns the bodies");
  static constexpr bool hasHistory = T::hasHistory;
  static constexpr bool needsRotation = T::needsRotation;
  static constexpr bool hasRollingHistory = R::betweenBodies;
};

}  // namespace silodem::contact
