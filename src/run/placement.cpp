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
  existing_.resize(grid_.cellCount());
  acceptedCells_.resize(grid_.cellCount());
  const auto& st = world.store;
  for (std::uint32_t i = 0; i < st.owned; ++i) {
    // Only particles that can reach into the box matter.
    const Vec3& x = st.position[i];
    if (((x.array() < box.min.array() - 2.0 * rmax) || (x.array() > box.max.array() + 2.0 * rmax)).any()) continue;
    existing_[grid_.cellOf(x)].push_back(i);
  }
}

template <class Position, class Radius, class Hit>
bool Placement::visitOverlaps(const Candidate& c, const Cells& cells, Position position, Radius radius, Hit hit) const {
  const auto centre = grid_.cellCoordinates(c.x);
  bool any = false;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const std::array<int, 3> cell{centre[0] + dx, centre[1] + dy, centre[2] + dz};
        if (cell[0] < 0 || cell[1] < 0 || cell[2] < 0 || cell[0] >= grid_.dims()[0] || cell[1] >= grid_.dims()[1] ||
            cell[2] >= grid_.dims()[2])
          continue;
        for (std::uint32_t k : cells[grid_.cellIndex(cell)]) {
          if (spheresOverlap(position(k), radius(k), c.x, c.r)) {
            any = true;
            if (!hit(k)) return true;
          }
        }
      }
  return any;
}

template <class Position, class Radius>
bool Placement::overlapsIn(const Candidate& c, const Cells& cells, Position position, Radius radius) const {
  return visitOverlaps(c, cells, position, radius, [](std::uint32_t) { return false; });
}

std::vector<std::uint32_t> Placement::overlapping(const Candidate& c) const {
  std::vector<std::uint32_t> out;
  const auto& st = world_.store;
  visitOverlaps(
      c, existing_, [&](std::uint32_t i) { return st.position[i]; }, [&](std::uint32_t i) { return st.radius[i]; },
      [&](std::uint32_t i) {
        out.push_back(i);
        return true;
      });
  return out;
}

void Placement::place(std::int64_t attempts, const std::function<Candidate(std::int64_t)>& draw,
                      const std::function<bool(const Candidate&)>& take) {
  const auto& st = world_.store;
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
      bool hit = overlapsIn(
          c, existing_, [&](std::uint32_t i) { return st.position[i]; }, [&](std::uint32_t i) { return st.radius[i]; });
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
      if (blocked[static_cast<std::size_t>(k)] ||
          overlapsIn(
              c, acceptedCells_, [&](std::uint32_t i) { return accepted_[i].x; },
              [&](std::uint32_t i) { return accepted_[i].r; }))
        continue;
      acceptedCells_[grid_.cellOf(c.x)].push_back(static_cast<std::uint32_t>(accepted_.size()));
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
