#pragma once
// Internal to the run module: new particles placed without overlap, the same on any rank count.
#include <cstdint>
#include <functional>
#include <vector>

#include "silodem/core/vec3.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/run/world.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::run {

struct Candidate {
  Vec3 x = Vec3::Zero();
  double r = 0.0;
  std::int64_t tag = 0;  // the caller's: which particle this is a try for
};

// New particles placed in `box` without overlap, the same on any rank count. This rank's particles that
// can reach into the box are binned once; place() may then be called several times (rounds of tries),
// and every candidate accepted so far, in any call, stays in the way of the later ones.
class Placement {
 public:
  Placement(const World& world, const parallel::Context& context, const scene::Box& box, double largestNewRadius);

  // Examines candidates draw(0) .. draw(attempts − 1) in order and accepts those that overlap no
  // particle on any rank, no active wall and no candidate accepted before; `take` gets each accepted
  // one and returns whether more are wanted. Every rank examines the same candidates and gets the same
  // answers (one reduction per batch).
  void place(std::int64_t attempts, const std::function<Candidate(std::int64_t)>& draw,
             const std::function<bool(const Candidate&)>& take);
  // In the order accepted.
  const std::vector<Candidate>& accepted() const { return accepted_; }
  // This rank's particles (those binned at construction) that a sphere `c` overlaps, as store indices;
  // no reduction, and walls and accepted candidates are not looked at.
  std::vector<std::uint32_t> overlapping(const Candidate& c) const;

 private:
  // Calls hit(k) for each k that `inCell(cell, visit)` visits in the cells around `c` and that `c`
  // overlaps, until hit returns false; returns whether one did.
  template <class InCell, class Position, class Radius, class Hit>
  bool visitOverlaps(const Candidate& c, InCell inCell, Position position, Radius radius, Hit hit) const;
  template <class Hit>
  bool visitExisting(const Candidate& c, Hit hit) const;  // this rank's particles
  bool overlapsAccepted(const Candidate& c) const;

  const World& world_;
  const parallel::Context& context_;
  // This rank's particles that can reach into the box (store slots), binned in grid_: 4 B a cell, not a
  // list a cell (a source's region may have a hundred thousand cells, binned at every insertion).
  geometry::CellGrid grid_;
  std::vector<std::uint32_t> nearby_;
  std::vector<Candidate> accepted_;
  // The accepted candidates by cell: each cell's last one, and each one's predecessor in its cell.
  static constexpr std::uint32_t none = ~std::uint32_t{0};
  std::vector<std::uint32_t> lastAcceptedInCell_, previousAccepted_;
};

// A radius from the distribution; `uniform(k)` is the k-th uniform draw in [0, 1) for this particle.
double drawRadius(const scene::RadiusDistribution& d, const std::function<double(std::uint64_t)>& uniform);

}  // namespace silodem::run
