#include "placement.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "silodem/core/sphere.hpp"

namespace silodem::run {

Placement::Placement(const World& world, const parallel::Context& context, const scene::Box& box,
                     double largestNewRadius)
    : world_(world), context_(context) {
  const double rmax = std::max(largestNewRadius, world.largestRadius);
  grid_ = geometry::CellGrid(box.min, box.max, 2.0 * rmax);
  lastAcceptedInCell_.assign(grid_.cellCount(), none);
  const auto& st = world.store;
  std::vector<Vec3> positions;
  for (std::uint32_t i = 0; i < st.owned; ++i) {
    // Only particles that can reach into the box matter.
    const Vec3& x = st.position[i];
    if (((x.array() < box.min.array() - 2.0 * rmax) || (x.array() > box.max.array() + 2.0 * rmax)).any()) continue;
    nearby_.push_back(i);
    positions.push_back(x);
  }
  grid_.bin(positions);
}

template <class InCell, class Position, class Radius, class Hit>
bool Placement::visitOverlaps(const Candidate& c, InCell inCell, Position position, Radius radius, Hit hit) const {
  const auto centre = grid_.cellCoordinates(c.x);
  bool any = false, more = true;
  for (int dz = -1; dz <= 1 && more; ++dz)
    for (int dy = -1; dy <= 1 && more; ++dy)
      for (int dx = -1; dx <= 1 && more; ++dx) {
        const std::array<int, 3> cell{centre[0] + dx, centre[1] + dy, centre[2] + dz};
        if (cell[0] < 0 || cell[1] < 0 || cell[2] < 0 || cell[0] >= grid_.dims()[0] || cell[1] >= grid_.dims()[1] ||
            cell[2] >= grid_.dims()[2])
          continue;
        inCell(grid_.cellIndex(cell), [&](std::uint32_t k) {
          if (more && spheresOverlap(position(k), radius(k), c.x, c.r)) {
            any = true;
            more = hit(k);
          }
        });
      }
  return any;
}

template <class Hit>
bool Placement::visitExisting(const Candidate& c, Hit hit) const {
  const auto& st = world_.store;
  return visitOverlaps(
      c,
      [&](std::uint32_t cell, auto&& visit) {
        const auto range = grid_.range(cell);
        for (std::uint32_t k = range.begin; k < range.end; ++k) visit(nearby_[grid_.order()[k]]);
      },
      [&](std::uint32_t i) { return st.position[i]; }, [&](std::uint32_t i) { return st.radius[i]; }, hit);
}

bool Placement::overlapsAccepted(const Candidate& c) const {
  return visitOverlaps(
      c,
      [&](std::uint32_t cell, auto&& visit) {
        for (std::uint32_t k = lastAcceptedInCell_[cell]; k != none; k = previousAccepted_[k]) visit(k);
      },
      [&](std::uint32_t k) { return accepted_[k].x; }, [&](std::uint32_t k) { return accepted_[k].r; },
      [](std::uint32_t) { return false; });
}

std::vector<std::uint32_t> Placement::overlapping(const Candidate& c) const {
  std::vector<std::uint32_t> out;
  visitExisting(c, [&](std::uint32_t i) {
    out.push_back(i);
    return true;
  });
  return out;
}

void Placement::place(std::int64_t attempts, const std::function<Candidate(std::int64_t)>& draw,
                      const std::function<bool(const Candidate&)>& take) {
  const std::int64_t batch = 4096;
  std::vector<Candidate> candidates;
  std::vector<std::int64_t> blocked;
  bool wanted = true;
  for (std::int64_t first = 0; first < attempts && wanted; first += batch) {
    const std::int64_t count = std::min(batch, attempts - first);
    candidates.clear();
    blocked.assign(static_cast<std::size_t>(count), 0);
    for (std::int64_t k = 0; k < count; ++k) {
      const Candidate c = draw(first + k);
      candidates.push_back(c);
      bool hit = visitExisting(c, [](std::uint32_t) { return false; });
      for (const auto& wall : world_.walls)
        if (!hit && wall.active()) {
          const auto closest = wall.closestPoint(c.x);
          hit = closest.signedHeight > 0.0 && (closest.point - c.x).squaredNorm() < c.r * c.r;
        }
      blocked[static_cast<std::size_t>(k)] = hit ? 1 : 0;
    }
    context_.sumInPlace(blocked);
    for (std::int64_t k = 0; k < count && wanted; ++k) {
      const Candidate& c = candidates[static_cast<std::size_t>(k)];
      if (blocked[static_cast<std::size_t>(k)] || overlapsAccepted(c)) continue;
      const std::uint32_t cell = grid_.cellOf(c.x);
      previousAccepted_.push_back(lastAcceptedInCell_[cell]);
      lastAcceptedInCell_[cell] = static_cast<std::uint32_t>(accepted_.size());
      accepted_.push_back(c);
      wanted = take(c);
    }
  }
}

double drawRadius(const scene::RadiusDistribution& d, const std::function<double(std::uint64_t)>& uniform) {
  using Kind = scene::RadiusDistribution::Kind;
  switch (d.kind) {
    case Kind::Fixed: return d.min;
    case Kind::Uniform: return d.min + (d.max - d.min) * uniform(0);
    case Kind::Normal:
      // Box–Muller; a draw outside [min, max] is drawn again (a truncated normal).
      for (std::uint64_t k = 0; k < 64; ++k) {
        const double u1 = 1.0 - uniform(2 * k), u2 = uniform(2 * k + 1);
        const double r = d.mean + d.stddev * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
        if (r >= d.min && r <= d.max) return r;
      }
      return d.mean;
    case Kind::Table: {
      const double u = uniform(0);
      const auto it = std::upper_bound(d.cumulative.begin(), d.cumulative.end(), u);
      return d.sizes[std::min<std::size_t>(static_cast<std::size_t>(it - d.cumulative.begin()), d.sizes.size() - 1)];
    }
  }
  return d.min;
}

}  // namespace silodem::run
