#pragma once
// Candidate contacts in contiguous arrays, rebuilt only when two particles, or a particle and a wall,
// may have come nearer by the skin since the last build (run/rebuild_schedule.hpp): particle pairs
// closer than r_a + r_b + skin and particle–wall pairs closer than r + skin.
#include <cstdint>
#include <span>
#include <vector>

#include "silodem/contact/summation_order.hpp"
#include "silodem/core/vec3.hpp"
#include "silodem/geometry/cell_grid.hpp"
#include "silodem/geometry/wall.hpp"
#include "silodem/particles/store.hpp"

namespace silodem::contact {

struct PairList {
  // Each pair once, lower id first: a pair's force is a pure function of the two states, evaluated in
  // one order whatever rank or slot the particles are in.
  std::vector<std::uint32_t> a, b;
  // Per pair, bit touchingNow: whether it touched at the last evaluation (a pair apart stays zeroed
  // without being rewritten each step: memory traffic is what limits two ranks sharing a machine); bit
  // inActiveParts: its entries lie in its particles' active parts (activeEnd).
  std::vector<std::uint8_t> touching;
  static constexpr std::uint8_t touchingNow = 1, inActiveParts = 2;
  bool touches(std::size_t p) const { return (touching[p] & touchingNow) != 0; }
  std::vector<Vec3> spring;         // tangential history, only for laws with history
  std::vector<Vec3> rollingSpring;  // N m, rolling history, only for laws with rolling between bodies
  std::vector<Vec3> force;   // on a, this step (b gets the opposite); laws without torque
  // Laws with torque keep what the per-particle sum reads side by side (one read instead of three).
  // Friction alone: the force and the pair's lopsidedness s = (r_a − r_b)/|d|; the sum forms each side's
  // torque from them and the centres (pairTorque): 32 bytes, not the 72 of both torques. With one radius
  // (oneRadius) s is 0, and large lists keep the force alone, in `force`: 24 bytes (leversKept).
  struct Lever {
    Vec3 force;
    double lopsided;
  };
  std::vector<Lever> lever;
  // Rolling between bodies adds a torque of its own to each side: both torques are kept.
  struct Action {
    Vec3 force, torqueA, torqueB;
  };
  std::vector<Action> action;
  std::vector<double> rollingLimit;  // μr R* Fn of the pair this step; laws with rolling resistance only
  // Per particle, its pairs in partner-id order (the canonical summation order, summation_order.hpp).
  std::vector<std::uint32_t> start;
  std::vector<PairSide> entries;
  std::uint32_t partnerOf(PairSide side) const { return side.isSecond() ? a[side.pair()] : b[side.pair()]; }  // its slot
  // Per particle, the end of the active part of its entries, [start[i], activeEnd[i]): the pairs that
  // have touched since the lists' first evaluation, still in partner-id order; the rest, apart all that
  // time, lie after it, and the per-particle sum does not read them (their forces are zero: a dense bed's
  // candidates touch about two times in three). After a build every entry is active until the sum after
  // the first evaluation leaves only those touching then (settleActiveParts); a pair that begins to touch
  // outside the active parts is noted by the pair pass (`begunOutside`) and moved in before the sum.
  std::vector<std::uint32_t> activeEnd;
  bool activePartsSettled = false;
  std::vector<std::uint32_t> begunOutside;
  // Bit b (word b / 64): the owned slots [8b, 8b + 8) were all in flight (no active pair, no wall
  // candidate) at the last sum, their forces and torques zero. Such grains stay in flight until the next
  // build, so the sum writes their zeros only after a build and the next kick-drift pass does not read
  // them (integrate::kickDrift). Cleared at each build.
  std::vector<std::uint64_t> inFlightBlocks;
  std::size_t size() const { return a.size(); }
  // Pairs [0, interior) join two owned particles; the rest have a ghost, whose fresh state arrives
  // from its owner while the interior pairs are computed.
  std::size_t interior = 0;
  // The radius of every particle at the last build when they all had one, else 0 (mixed sizes).
  double oneRadius = 0.0;
  // The material of every particle at the last build when they all had one, else −1 (the pair pass then
  // reads no materials).
  std::int32_t oneMaterial = -1;
  // Whether a law with levers keeps them (`lever`) or the force alone (`force`): one radius, and at least
  // forceAloneFrom pairs. Smaller lists keep levers: with the force alone (the same bits) box-settle's
  // force passes ran 4-7 % slower at 20,000 beads and 18 % at 100,000 (docs/benchmarks.md, "Blocks given
  // back"); at a million the bytes decide the peak memory.
  static constexpr std::size_t forceAloneByDefaultFrom = std::size_t{1} << 21;
  std::size_t forceAloneFrom = forceAloneByDefaultFrom;
  bool leversKept() const { return oneRadius == 0.0 || size() < forceAloneFrom; }
  // Distance tests the last build made: its cost, deterministic (what the mixture tests bound).
  std::uint64_t distanceTests = 0;

  // What one pair takes in these lists for a law with these effects (silodem check's memory estimate),
  // and of it, its action this step (freed over a rebuild); `forceAlone`: as leversKept() false.
  static std::size_t actionBytesPerPair(bool torque, bool rollingHistory, bool rollingLimit, bool forceAlone) {
    const std::size_t kept = rollingHistory ? sizeof(Action) : torque && !forceAlone ? sizeof(Lever) : sizeof(Vec3);
    return kept + (rollingLimit ? sizeof(double) : 0);
  }
  // What one particle takes in these lists besides its pairs: its start and active end.
  static constexpr std::size_t bytesPerParticle = 2 * sizeof(std::uint32_t);
  static std::size_t bytesPerPair(bool torque, bool history, bool rollingHistory, bool rollingLimit, bool forceAlone) {
    std::size_t bytes = 2 * sizeof(std::uint32_t) + sizeof(std::uint8_t) + 2 * sizeof(PairSide) +
                        actionBytesPerPair(torque, rollingHistory, rollingLimit, forceAlone);
    if (history) bytes += sizeof(Vec3);
    if (rollingHistory) bytes += 2 * sizeof(Vec3);  // spring and torque
    return bytes;
  }
};

// Before a per-particle sum: after a build, each particle's entries touching at the first evaluation
// first (in partner-id order), the rest after them; later, the pairs the pair passes found beginning to
// touch outside the active parts moved into them, in partner-id order. The sum's bits do not change: the
// entries it leaves out add zeros.
void settleActiveParts(const particles::ParticleStore& store, PairList& pairs);

struct WallList {
  // Per particle, candidate walls in wall-index order.
  std::vector<std::uint32_t> start;
  std::vector<std::uint32_t> wall;
  std::vector<Vec3> spring;         // only for laws with history
  std::vector<Vec3> rollingSpring;  // only for laws with rolling between bodies
};

// Builds the pair candidates of the particles; `grid` must have been binned with them. Spheres of
// similar size search the link cells; when the largest is more than about twice the smallest, the
// search goes by levels of cells sized to each particle (Ogarko & Luding 2012, a hierarchical grid), so
// that the cost stays near O(N) for any size ratio.
void buildPairList(const particles::ParticleStore& store, const geometry::CellGrid& grid, double skin, PairList& pairs);

// Builds the wall candidates of every particle against the active walls.
void buildWallList(const particles::ParticleStore& store, const geometry::CellGrid& grid,
                   const std::vector<geometry::Wall>& walls, double skin, WallList& list);

// Frees what the lists keep per contact before they are rebuilt, so that the new lists are not built
// beside the old states (a run's memory peaks at its rebuilds): this step's pair actions, which are
// cleared after the build anyway (releasePairActions, before the springs are saved), and the springs
// once saved by id (releaseSprings).
void releasePairActions(PairList& pairs);
void releaseSprings(PairList& pairs, WallList& walls);

// Moves tangential springs from the previous lists onto the new ones, matched by ids: the spring
// belongs to the contact, not to the slots the particles happen to be in.
struct SavedSprings {
  struct PairSpring {
    ParticleId a, b;
    Vec3 spring;
  };
  struct WallSpring {
    ParticleId particle;
    std::uint32_t wall;
    Vec3 spring;
  };
  std::vector<PairSpring> pairs;
  std::vector<WallSpring> walls;
  // The rolling springs, beside pairs and walls index for index; empty for laws without rolling history
  // (40 bytes a contact, not 64: the saved springs sit beside the new lists through a rebuild).
  std::vector<Vec3> pairRolling, wallRolling;
};
// By ids, as restoreSprings expects; the first `sortedPairs` pairs and `sortedWalls` wall springs are in
// order already (those a migration appended come after them).
void sortSprings(SavedSprings& saved, std::size_t sortedPairs = 0, std::size_t sortedWalls = 0);
// With `ownedOnly`, each spring once over all ranks: pairs whose lower-id particle is owned here, and the
// owned particles' wall contacts.
SavedSprings saveSprings(const particles::ParticleStore& store, const PairList& pairs, const WallList& walls,
                         bool ownedOnly = false);
// `rolling`: the lists keep rolling springs too.
void restoreSprings(const particles::ParticleStore& store, const SavedSprings& saved, PairList& pairs, WallList& walls,
                    bool rolling = false);

}  // namespace silodem::contact
