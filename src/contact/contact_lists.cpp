#include "silodem/contact/contact_lists.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <span>
#include <tuple>

#include "silodem/core/refill.hpp"
#include "silodem/core/wide.hpp"

namespace silodem::contact {

namespace {

// The pairs with a ghost, kept apart while searching (few: those along the rank boundary) and put after
// the interior ones (see PairList::interior), so that ordering the list needs no copy of it.
struct BoundaryPairs {
  std::vector<std::uint32_t> a, b;
};

// Appends, growing by an eighth rather than std::vector's doubling: a list of millions would otherwise
// take three times its size while it moves, at the rebuild, where a run's memory peaks.
void append(std::vector<std::uint32_t>& list, std::uint32_t value) {
  if (list.size() == list.capacity()) list.reserve(list.size() + list.size() / 8 + 1024);
  list.push_back(value);
}

// A candidate found: lower id first, with the boundary pairs when either side is a ghost.
void keepPair(const particles::ParticleStore& s, std::uint32_t i, std::uint32_t j, PairList& pairs,
              BoundaryPairs& boundary) {
  const bool first = s.id[i] < s.id[j];
  const bool crossing = i >= s.owned || j >= s.owned;
  append(crossing ? boundary.a : pairs.a, first ? i : j);
  append(crossing ? boundary.b : pairs.b, first ? j : i);
}

void addPair(const particles::ParticleStore& s, std::uint32_t i, std::uint32_t j, double skin, PairList& pairs,
             BoundaryPairs& boundary) {
  const bool ghostI = i >= s.owned, ghostJ = j >= s.owned;
  if (ghostI && ghostJ) return;  // two ghosts: their owners see the pair
  ++pairs.distanceTests;
  const double reach = s.radius[i] + s.radius[j] + skin;
  if ((s.position[i] - s.position[j]).squaredNorm() >= reach * reach) return;
  keepPair(s, i, j, pairs, boundary);
}

// Particle i against the particles order[from, to), as addPair each; on AVX-512 eight at a time, the
// found ones compressed (most candidates of a cell's neighbours are not within reach).
void addPairs(const particles::ParticleStore& s, std::uint32_t i, const std::uint32_t* order, std::uint32_t from,
              std::uint32_t to, double skin, PairList& pairs, BoundaryPairs& boundary) {
#if defined(SILODEM_WIDE)
  if (to - from <= 2) {  // as under a stream: masked gathers for one or two cost more than they save
    for (std::uint32_t q = from; q < to; ++q) addPair(s, i, order[q], skin, pairs, boundary);
    return;
  }
  const Vec3& xi = s.position[i];
  const Wide x{xi.x()}, y{xi.y()}, z{xi.z()}, ri{s.radius[i]};
  const bool ghostI = i >= s.owned;
  const __m256i owned = _mm256_set1_epi32(static_cast<std::int32_t>(s.owned));
  alignas(32) std::uint32_t near[8];
  for (std::uint32_t q = from; q < to; q += 8) {
    __mmask8 lanes = to - q >= 8 ? 0xff : static_cast<__mmask8>((1u << (to - q)) - 1);
    const __m256i j = _mm256_maskz_loadu_epi32(lanes, order + q);
    if (ghostI) lanes &= _mm256_cmplt_epu32_mask(j, owned);  // two ghosts: their owners see the pair
    pairs.distanceTests += static_cast<std::uint64_t>(std::popcount(static_cast<unsigned>(lanes)));
    const WideVec3 xj = loadEach(s.position, j);
    const WideVec3 d{x - xj.x, y - xj.y, z - xj.z};
    const Wide reach = ri + Wide(_mm512_mask_i32gather_pd(_mm512_setzero_pd(), lanes, j, s.radius.data(), 8)) + skin;
    const __mmask8 found = (d.squaredNorm() < reach * reach).bits & lanes;
    if (found == 0) continue;
    _mm256_store_si256(reinterpret_cast<__m256i*>(near), _mm256_maskz_compress_epi32(found, j));
    for (int k = 0, count = std::popcount(static_cast<unsigned>(found)); k < count; ++k)
      keepPair(s, i, near[k], pairs, boundary);
  }
#else
  for (std::uint32_t q = from; q < to; ++q) addPair(s, i, order[q], skin, pairs, boundary);
#endif
}

// Levels of cells doubling in edge from the smallest sphere's reach up to the largest's; each particle
// sits in the level whose edge first holds its diameter plus the skin, keyed by cell. A particle finds
// its partners in its own level and the finer ones (each pair once: larger particle first, or lower
// slot within a level), scanning rows of cells with a binary search each, so no level needs a dense
// array of cells however fine it is.
class LevelGrid {
 public:
  LevelGrid(const particles::ParticleStore& s, const Vec3& origin, double smallest, double largest, double skin)
      : origin_(origin) {
    for (double edge = 2.0 * smallest + skin;; edge *= 2.0) {
      levels_.push_back({edge, 0.0, {}});
      if (edge >= 2.0 * largest + skin) break;
    }
    levelOf_.resize(s.size());
    for (std::uint32_t i = 0; i < s.size(); ++i) {
      std::size_t k = 0;
      while (levels_[k].edge < 2.0 * s.radius[i] + skin) ++k;
      levelOf_[i] = static_cast<std::uint8_t>(k);
      Level& level = levels_[k];
      level.maxRadius = std::max(level.maxRadius, s.radius[i]);
      level.entries.push_back({key(coordinates(s.position[i], level.edge)), i});
    }
    for (auto& level : levels_) std::sort(level.entries.begin(), level.entries.end());
  }

  template <class Visit>
  void partners(const particles::ParticleStore& s, std::uint32_t i, double skin, Visit&& visit) const {
    const std::size_t own = levelOf_[i];
    for (std::size_t k = 0; k <= own; ++k) {
      const Level& level = levels_[k];
      if (level.entries.empty()) continue;
      const double reach = s.radius[i] + level.maxRadius + skin;
      const auto lo = coordinates(s.position[i] - Vec3::Constant(reach), level.edge);
      const auto hi = coordinates(s.position[i] + Vec3::Constant(reach), level.edge);
      for (std::uint32_t z = lo[2]; z <= hi[2]; ++z)
        for (std::uint32_t y = lo[1]; y <= hi[1]; ++y) {
          auto it = std::lower_bound(level.entries.begin(), level.entries.end(), Entry{key({lo[0], y, z}), 0});
          const std::uint64_t last = key({hi[0], y, z});
          for (; it != level.entries.end() && it->key <= last; ++it)
            if (k < own || it->particle > i) visit(it->particle);
        }
    }
  }

  std::size_t levels() const { return levels_.size(); }

 private:
  struct Entry {
    std::uint64_t key;
    std::uint32_t particle;
    bool operator<(const Entry& o) const { return key < o.key || (key == o.key && particle < o.particle); }
  };
  struct Level {
    double edge, maxRadius;
    std::vector<Entry> entries;
  };
  static constexpr std::uint32_t coordinateLimit = (1u << 21) - 1;
  // Clamped like the link cells: a point outside the grid joins its border cells.
  std::array<std::uint32_t, 3> coordinates(const Vec3& p, double edge) const {
    std::array<std::uint32_t, 3> c;
    for (int k = 0; k < 3; ++k)
      c[k] = static_cast<std::uint32_t>(std::clamp((p[k] - origin_[k]) / edge, 0.0, double(coordinateLimit)));
    return c;
  }
  static std::uint64_t key(const std::array<std::uint32_t, 3>& c) {
    return (std::uint64_t{c[2]} << 42) | (std::uint64_t{c[1]} << 21) | c[0];
  }
  Vec3 origin_;
  std::vector<Level> levels_;
  std::vector<std::uint8_t> levelOf_;
};

// Each particle's entries sorted by partner id. Comparisons of ids in no order would mispredict about
// every other time; on AVX-512 a particle of at most 16 entries (all but the largest of a wide size
// range) gets each entry's place as the count of smaller ids, sixteen compared at once (ids are distinct).
void sortEntriesByPartner(const particles::ParticleStore& s, PairList& pairs) {
  const std::uint32_t* const partnerOf[2] = {pairs.b.data(), pairs.a.data()};  // by side: the first's is b
  auto partner = [&](PairSide side) { return s.id[partnerOf[side.isSecond()][side.pair()]]; };
  for (std::size_t i = 0; i + 1 < pairs.start.size(); ++i) {
    const auto first = pairs.entries.begin() + pairs.start[i], last = pairs.entries.begin() + pairs.start[i + 1];
#if defined(SILODEM_WIDE)
    constexpr std::size_t few = 16;
    const std::size_t count = static_cast<std::size_t>(last - first);
    if (count <= few) {
      alignas(64) ParticleId ids[few];
      PairSide sides[few];
      for (std::size_t k = 0; k < count; ++k) {
        sides[k] = first[k];
        ids[k] = partner(sides[k]);
      }
      std::fill(ids + count, ids + few, std::numeric_limits<ParticleId>::max());  // below no id
      const __m512i low = _mm512_load_si512(ids), high = _mm512_load_si512(ids + 8);
      for (std::size_t k = 0; k < count; ++k) {
        const __m512i id = _mm512_set1_epi64(static_cast<long long>(ids[k]));
        first[std::popcount(static_cast<unsigned>(_mm512_cmplt_epu64_mask(low, id))) +
              std::popcount(static_cast<unsigned>(_mm512_cmplt_epu64_mask(high, id)))] = sides[k];
      }
      continue;
    }
#endif
    std::sort(first, last, [&](PairSide l, PairSide r) { return partner(l) < partner(r); });
  }
}

}  // namespace

void buildPairList(const particles::ParticleStore& s, const geometry::CellGrid& grid, double skin, PairList& pairs) {
  pairs.a.clear();
  pairs.b.clear();
  pairs.distanceTests = 0;
  double smallest = std::numeric_limits<double>::infinity(), largest = 0.0;
  for (double r : s.radius) {
    smallest = std::min(smallest, r);
    largest = std::max(largest, r);
  }
  pairs.oneRadius = s.size() > 0 && smallest == largest ? largest : 0.0;
  pairs.oneMaterial = s.size() > 0 && std::all_of(s.material.begin(), s.material.end(),
                                                  [&](std::int32_t m) { return m == s.material[0]; })
                          ? s.material[0]
                          : -1;
  BoundaryPairs boundary;
  std::optional<LevelGrid> levels;
  if (s.size() > 0 && 2.0 * largest + skin > 2.0 * (2.0 * smallest + skin)) {
    levels.emplace(s, grid.origin(), smallest, largest, skin);
    for (std::uint32_t i = 0; i < s.size(); ++i)
      levels->partners(s, i, skin, [&](std::uint32_t j) { addPair(s, i, j, skin, pairs, boundary); });
  }
  const auto& dims = grid.dims();
  const auto& order = grid.order();
  // Half stencil, so each pair is seen once: the particles after this one in its cell and the next cell
  // along x (one part of the order), and four rows of three cells above (each one part too).
  static constexpr int rows[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};  // (dy, dz)
  for (std::size_t k = 0, cells = levels ? 0 : grid.occupiedCount(); k < cells; ++k) {
    const auto cell = grid.occupied(k);
    const auto [x, y, z] = grid.coordinatesOfCell(cell.cell);
    const std::uint32_t along = x + 1 < dims[0] ? grid.range(cell.cell, cell.cell + 1).end : cell.end;
    geometry::CellGrid::Range above[4];
    for (int r = 0; r < 4; ++r) {
      const int ny = y + rows[r][0], nz = z + rows[r][1];
      if (ny < 0 || ny >= dims[1] || nz >= dims[2]) continue;
      above[r] = grid.range(grid.cellIndex({std::max(x - 1, 0), ny, nz}), grid.cellIndex({std::min(x + 1, dims[0] - 1), ny, nz}));
    }
    for (std::uint32_t p = cell.begin; p < cell.end; ++p) {
      const std::uint32_t i = order[p];
      addPairs(s, i, order.data(), p + 1, along, skin, pairs, boundary);
      for (const auto& row : above) addPairs(s, i, order.data(), row.begin, row.end, skin, pairs, boundary);
    }
  }

  // Interior pairs first (see PairList::interior), each group in the order found.
  pairs.interior = pairs.a.size();
  pairs.a.reserve(pairs.a.size() + boundary.a.size());  // exactly: insert would double
  pairs.b.reserve(pairs.b.size() + boundary.b.size());
  pairs.a.insert(pairs.a.end(), boundary.a.begin(), boundary.a.end());
  pairs.b.insert(pairs.b.end(), boundary.b.begin(), boundary.b.end());
  if (pairs.a.capacity() > pairs.size() + pairs.size() / 4) {  // grown past the last build's: no slack kept
    pairs.a.shrink_to_fit();
    pairs.b.shrink_to_fit();
  }

  // Per-particle entries sorted by partner id.
  const std::size_t n = s.size();
  refill(pairs.start, n + 1, 0);
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    ++pairs.start[pairs.a[p] + 1];
    ++pairs.start[pairs.b[p] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) pairs.start[i + 1] += pairs.start[i];
  refill(pairs.entries, pairs.start[n], {});
  // Each particle's start serves as its cursor (no scratch), then is shifted back.
  for (std::uint32_t p = 0; p < pairs.size(); ++p) {
    pairs.entries[pairs.start[pairs.a[p]]++] = PairSide(p, false);
    pairs.entries[pairs.start[pairs.b[p]]++] = PairSide(p, true);
  }
  for (std::size_t i = n; i > 0; --i) pairs.start[i] = pairs.start[i - 1];
  pairs.start[0] = 0;
  sortEntriesByPartner(s, pairs);

  // Restored springs of pairs apart are cleared at the first pass; every entry active until the sum after it.
  refill(pairs.touching, pairs.size(), PairList::touchingNow | PairList::inActiveParts);
  refill(pairs.activeEnd, n, 0);
  std::copy(pairs.start.begin() + 1, pairs.start.end(), pairs.activeEnd.begin());
  pairs.activePartsSettled = false;
  pairs.inFlightBlocks.clear();
  pairs.begunOutside.clear();
  pairs.begunOutside.reserve(pairs.size() / 64 + 64);  // what the steps until the next build may note
}

void settleActiveParts(const particles::ParticleStore& s, PairList& pairs) {
  auto partnerId = [&](PairSide side) { return s.id[pairs.partnerOf(side)]; };
  if (!pairs.activePartsSettled) {
    // Each entry written to both lists and counted in one, without a branch: which pairs touch is
    // not to be predicted.
    std::vector<PairSide> apart;
    for (std::size_t i = 0; i + 1 < pairs.start.size(); ++i) {
      std::uint32_t kept = pairs.start[i], left = 0;
      if (apart.size() < pairs.start[i + 1] - pairs.start[i]) apart.resize(pairs.start[i + 1] - pairs.start[i]);
      for (std::uint32_t k = pairs.start[i]; k < pairs.start[i + 1]; ++k) {
        const PairSide side = pairs.entries[k];
        const bool touches = pairs.touches(side.pair());
        pairs.entries[kept] = side;
        apart[left] = side;
        kept += touches;
        left += !touches;
      }
      std::copy(apart.begin(), apart.begin() + left, pairs.entries.begin() + kept);
      pairs.activeEnd[i] = kept;
    }
    for (auto& t : pairs.touching) t = (t & PairList::touchingNow) ? PairList::touchingNow | PairList::inActiveParts : 0;
    pairs.activePartsSettled = true;
    pairs.begunOutside.clear();
    return;
  }
  for (const std::uint32_t p : pairs.begunOutside) {
    if (pairs.touching[p] & PairList::inActiveParts) continue;  // noted by two passes before one sum
    pairs.touching[p] |= PairList::inActiveParts;
    for (const bool second : {false, true}) {
      const std::uint32_t x = second ? pairs.b[p] : pairs.a[p];
      const PairSide entry(p, second);
      std::uint32_t from = pairs.activeEnd[x];
      while (!(pairs.entries[from] == entry)) ++from;
      const ParticleId id = partnerId(entry);
      std::uint32_t to = pairs.activeEnd[x];
      while (to > pairs.start[x] && partnerId(pairs.entries[to - 1]) > id) --to;
      std::rotate(pairs.entries.begin() + to, pairs.entries.begin() + from, pairs.entries.begin() + from + 1);
      ++pairs.activeEnd[x];
    }
  }
  pairs.begunOutside.clear();
}

void buildWallList(const particles::ParticleStore& s, const geometry::CellGrid& grid,
                   const std::vector<geometry::Wall>& walls, double skin, WallList& list) {
  const std::size_t n = s.size();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> found;  // (particle, wall)
  double maxRadius = 0.0;
  for (double r : s.radius) maxRadius = std::max(maxRadius, r);
  const auto& order = grid.order();
  auto consider = [&](std::uint32_t begin, std::uint32_t end, std::uint32_t w) {
    for (std::uint32_t p = begin; p < end; ++p) {
      const std::uint32_t i = order[p];
      if (i >= s.owned) continue;  // a ghost's wall contacts belong to its owner
      const auto closest = walls[w].closestPoint(s.position[i]);
      const double limit = s.radius[i] + skin;
      // A centre slightly behind the plane may come back within the skin; farther is inactive.
      if (closest.signedHeight > -skin && (closest.point - s.position[i]).squaredNorm() < limit * limit)
        found.emplace_back(i, w);
    }
  };
  // Only the cells whose box comes within reach of a wall's plane (a slab across a tilted wall's box):
  // their centres' height above it within ±slab. The border cells hold whatever lies beyond them, so
  // all of those.
  const auto& dims = grid.dims();
  const Vec3& edge = grid.edge();
  auto heightOfCentre = [&](const geometry::Wall& wall, int x, int y, int z) {
    return wall.heightAbove(grid.origin() + Vec3(x + 0.5, y + 0.5, z + 0.5).cwiseProduct(edge));
  };
  struct Reach {
    std::uint32_t wall;
    std::array<int, 3> lo, hi;
    double slab;
  };
  std::vector<Reach> overOccupied;  // walls whose box spans more cells than are occupied
  for (std::uint32_t w = 0; w < walls.size(); ++w) {
    const auto& wall = walls[w];
    if (!wall.active()) continue;
    const Vec3 reach = Vec3::Constant(maxRadius + skin);
    const auto lo = grid.cellCoordinates(wall.boundsMin() - reach);
    const auto hi = grid.cellCoordinates(wall.boundsMax() + reach);
    const double slab = maxRadius + skin + 0.5 * wall.normal().cwiseAbs().dot(edge);
    // The box's rows (each one look-up of a run of cells) against the pass over the occupied cells (each
    // tested against every such wall): the fewer.
    const std::size_t boxRows = static_cast<std::size_t>(hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
    if (boxRows > grid.occupiedCount()) {
      overOccupied.push_back({w, lo, hi, slab});
      continue;
    }
    // The box's rows along x, each from the first to the last cell within the slab: consecutive cells, one
    // part of the order (under a pouring stream most are empty).
    auto visit = [&](int first, int last, int y, int z) {
      if (first > last) return;
      const auto r = grid.range(grid.cellIndex({first, y, z}), grid.cellIndex({last, y, z}));
      consider(r.begin, r.end, w);
    };
    constexpr double infinity = std::numeric_limits<double>::infinity();
    const int band = grid.rowsPerBand();
    for (int firstRow = lo[1] / band * band; firstRow <= hi[1]; firstRow += band)  // the cells' order
      for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = std::max(firstRow, lo[1]); y <= std::min(firstRow + band - 1, hi[1]); ++y) {
          int first = lo[0], last = hi[0];
          if (y != 0 && y != dims[1] - 1 && z != 0 && z != dims[2] - 1) {
            const double h0 = heightOfCentre(wall, 0, y, z), step = wall.normal().x() * edge.x();  // h0 + step x
            double from = -infinity, to = infinity;
            if (step != 0.0) {
              from = std::floor(std::min((-slab - h0) / step, (slab - h0) / step));
              to = std::ceil(std::max((-slab - h0) / step, (slab - h0) / step));
            } else if (!(std::abs(h0) < slab)) {
              from = infinity, to = -infinity;
            }
            const int inFirst = static_cast<int>(std::clamp(from, double(first), last + 1.0));
            const int inLast = static_cast<int>(std::clamp(to, first - 1.0, double(last)));
            // the border cells outside the run (the slab may lie wholly beyond one of them)
            const bool firstOutside = first == 0 && !(inFirst <= 0 && inLast >= 0);
            const bool lastOutside =
                last == dims[0] - 1 && !(inFirst <= last && inLast >= last) && !(last == 0 && firstOutside);
            if (firstOutside) visit(0, 0, y, z);
            if (lastOutside) visit(last, last, y, z);
            first = inFirst;
            last = inLast;
          }
          visit(first, last, y, z);
        }
  }
  if (!overOccupied.empty())  // the occupied cells, once for all those walls
    for (std::size_t k = 0; k < grid.occupiedCount(); ++k) {
      const auto cell = grid.occupied(k);
      const auto [x, y, z] = grid.coordinatesOfCell(cell.cell);
      const bool border = x == 0 || y == 0 || z == 0 || x == dims[0] - 1 || y == dims[1] - 1 || z == dims[2] - 1;
      for (const Reach& r : overOccupied)
        if (x >= r.lo[0] && x <= r.hi[0] && y >= r.lo[1] && y <= r.hi[1] && z >= r.lo[2] && z <= r.hi[2] &&
            (border || std::abs(heightOfCentre(walls[r.wall], x, y, z)) < r.slab))
          consider(cell.begin, cell.end, r.wall);
    }
  std::sort(found.begin(), found.end());
  refill(list.start, n + 1, 0);
  refill(list.wall, found.size(), 0);
  for (std::size_t k = 0; k < found.size(); ++k) {
    ++list.start[found[k].first + 1];
    list.wall[k] = found[k].second;
  }
  for (std::size_t i = 0; i < n; ++i) list.start[i + 1] += list.start[i];
}

void releasePairActions(PairList& pairs) {
  release(pairs.force);
  release(pairs.lever);
  release(pairs.action);
  release(pairs.rollingLimit);
}

void releaseSprings(PairList& pairs, WallList& walls) {
  release(pairs.spring);
  release(pairs.rollingSpring);
  release(walls.spring);
  release(walls.rollingSpring);
}

namespace {

// Whether a table over the ids' range beats searching or sorting `count` of them: when that range is at
// most four times their number (ids are dense in most runs; 4 B an id).
bool tabulateIds(ParticleId lowest, ParticleId highest, std::size_t count) { return highest - lowest < 4 * count; }

// The slots i with chosen[i], in increasing id: read off a table by id, else sorted.
std::vector<std::uint32_t> slotsById(const particles::ParticleStore& s, const std::vector<std::uint8_t>& chosen) {
  ParticleId lowest = std::numeric_limits<ParticleId>::max(), highest = 0;
  std::size_t count = 0;
  for (std::uint32_t i = 0; i < chosen.size(); ++i)
    if (chosen[i]) {
      lowest = std::min(lowest, s.id[i]);
      highest = std::max(highest, s.id[i]);
      ++count;
    }
  std::vector<std::uint32_t> slots;
  slots.reserve(count);
  if (count > 0 && tabulateIds(lowest, highest, count)) {
    constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> slotOfId(highest - lowest + 1, none);
    for (std::uint32_t i = 0; i < chosen.size(); ++i)
      if (chosen[i]) slotOfId[s.id[i] - lowest] = i;
    for (const std::uint32_t i : slotOfId)
      if (i != none) slots.push_back(i);
    return slots;
  }
  std::vector<std::pair<ParticleId, std::uint32_t>> byId;  // (id, slot)
  byId.reserve(count);
  for (std::uint32_t i = 0; i < chosen.size(); ++i)
    if (chosen[i]) byId.emplace_back(s.id[i], i);
  std::sort(byId.begin(), byId.end());
  for (const auto& entry : byId) slots.push_back(entry.second);
  return slots;
}

}  // namespace

SavedSprings saveSprings(const particles::ParticleStore& s, const PairList& pairs, const WallList& walls,
                         bool ownedOnly) {
  SavedSprings saved;
  // A contact's rolling spring: zero where its list keeps none (laws without rolling history).
  auto rollingOf = [](const std::vector<Vec3>& springs, std::size_t k) {
    return k < springs.size() ? springs[k] : Vec3::Zero();
  };
  auto kept = [&](const std::vector<Vec3>& springs, const std::vector<Vec3>& rollingSprings, std::size_t k) {
    return k < springs.size() && (!springs[k].isZero(0.0) || !rollingOf(rollingSprings, k).isZero(0.0));
  };
  auto pairKept = [&](std::uint32_t p) { return kept(pairs.spring, pairs.rollingSpring, p); };
  auto wallKept = [&](std::uint32_t k) { return kept(walls.spring, walls.rollingSpring, k); };
  const bool rolling = !pairs.rollingSpring.empty() || !walls.rollingSpring.empty();
  const std::size_t pairParticles = pairs.start.empty() ? 0 : pairs.start.size() - 1;
  const std::size_t wallParticles = walls.start.empty() ? 0 : walls.start.size() - 1;
  std::size_t particles = std::max(pairParticles, wallParticles);
  if (ownedOnly) particles = std::min(particles, s.owned);
  // The particles with a spring to save (on their side of a pair, the lower id's, or on a wall), found by
  // passes over the springs in memory order.
  std::vector<std::uint8_t> hasSpring(particles, 0);
  std::size_t pairCount = 0, wallCount = 0;
  for (std::uint32_t p = 0; p < pairs.spring.size(); ++p)
    if (pairs.a[p] < particles && pairKept(p)) {
      hasSpring[pairs.a[p]] = 1;
      ++pairCount;
    }
  for (std::uint32_t i = 0; i < std::min(particles, wallParticles); ++i)
    for (std::uint32_t k = walls.start[i]; k < walls.start[i + 1]; ++k)
      if (wallKept(k)) {
        hasSpring[i] = 1;
        ++wallCount;
      }
  // Each particle's springs come in its entries' order, by partner id (and its walls by index): taking
  // the particles by id gives the springs sorted as restoreSprings reads them, without sorting them.
  const std::vector<std::uint32_t> withSprings = slotsById(s, hasSpring);
  release(hasSpring);
  // Counted first: the saved springs live beside the lists through a rebuild, so no growth slack.
  saved.pairs.reserve(pairCount);
  saved.walls.reserve(wallCount);
  if (rolling) {
    saved.pairRolling.reserve(pairCount);
    saved.wallRolling.reserve(wallCount);
  }
  for (const std::uint32_t i : withSprings) {
    const ParticleId id = s.id[i];
    if (i < pairParticles)  // pairs with springs lie in the active parts (apart since the build: none)
      for (std::uint32_t k = pairs.start[i]; k < pairs.activeEnd[i]; ++k)
        if (const PairSide side = pairs.entries[k]; !side.isSecond() && pairKept(side.pair())) {
          const std::uint32_t p = side.pair();
          saved.pairs.push_back({id, s.id[pairs.b[p]], pairs.spring[p]});
          if (rolling) saved.pairRolling.push_back(rollingOf(pairs.rollingSpring, p));
        }
    if (i < wallParticles)
      for (std::uint32_t k = walls.start[i]; k < walls.start[i + 1]; ++k)
        if (wallKept(k)) {
          saved.walls.push_back({id, walls.wall[k], walls.spring[k]});
          if (rolling) saved.wallRolling.push_back(rollingOf(walls.rollingSpring, k));
        }
  }
  return saved;
}

namespace {

// Merges the sorted records [sorted, size) into the sorted ones before them, in place and from the back:
// only the tail is set aside (after a migration: the few that came in), each record before it moved once
// at most, and no second copy of the many (the saved springs of a million grains are 40 MB).
template <class Record, class Less>
void mergeTail(std::vector<Record>& records, std::size_t sorted, Less less) {
  const std::vector<Record> tail(records.begin() + static_cast<std::ptrdiff_t>(sorted), records.end());
  std::size_t head = sorted, left = tail.size(), to = records.size();
  while (left > 0) {
    if (head > 0 && less(tail[left - 1], records[head - 1]))
      records[--to] = records[--head];
    else
      records[--to] = tail[--left];
  }
}

// Sorts records by key, and the rolling springs beside them (if any) along with them; the first `sorted`
// are in order already.
template <class Record, class Key>
void sortBeside(std::vector<Record>& records, std::vector<Vec3>& rolling, std::size_t sorted, Key key) {
  const auto byKey = [&](const Record& l, const Record& r) { return key(l) < key(r); };
  if (rolling.empty()) {
    std::sort(records.begin() + static_cast<std::ptrdiff_t>(sorted), records.end(), byKey);
    mergeTail(records, sorted, byKey);
    return;
  }
  std::vector<std::uint32_t> order(records.size());
  std::iota(order.begin(), order.end(), 0u);
  const auto byIndex = [&](std::uint32_t l, std::uint32_t r) { return byKey(records[l], records[r]); };
  std::sort(order.begin() + static_cast<std::ptrdiff_t>(sorted), order.end(), byIndex);
  mergeTail(order, sorted, byIndex);
  std::vector<Record> sortedRecords;
  std::vector<Vec3> sortedRolling;
  sortedRecords.reserve(records.size());
  sortedRolling.reserve(records.size());
  for (std::uint32_t k : order) {
    sortedRecords.push_back(records[k]);
    sortedRolling.push_back(rolling[k]);
  }
  records = std::move(sortedRecords);
  rolling = std::move(sortedRolling);
}

// Where each particle's saved springs begin, in records sorted by particle id: a table by id (one read a
// particle, where a binary search costs about twenty scattered ones), else a binary search.
template <class Record>
class FirstById {
 public:
  using Iterator = typename std::vector<Record>::const_iterator;
  FirstById(const std::vector<Record>& records, ParticleId Record::*id) : records_(records), id_(id) {
    if (records.empty()) return;
    lowest_ = records.front().*id;
    highest_ = records.back().*id;
    if (!tabulateIds(lowest_, highest_, records.size())) return;
    first_.assign(highest_ - lowest_ + 1, none);
    for (std::size_t k = records.size(); k-- > 0;) first_[records[k].*id - lowest_] = static_cast<std::uint32_t>(k);
  }
  // The first record of `particle`, or the end when it has none.
  Iterator operator()(ParticleId particle) const {
    if (records_.empty() || particle < lowest_ || particle > highest_) return records_.end();
    if (first_.empty())
      return std::lower_bound(records_.begin(), records_.end(), particle,
                              [&](const Record& r, ParticleId x) { return r.*id_ < x; });
    const std::uint32_t k = first_[particle - lowest_];
    return k == none ? records_.end() : records_.begin() + k;
  }

 private:
  static constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  const std::vector<Record>& records_;
  ParticleId Record::*id_;
  ParticleId lowest_ = 0, highest_ = 0;
  std::vector<std::uint32_t> first_;
};

}  // namespace

void sortSprings(SavedSprings& saved, std::size_t sortedPairs, std::size_t sortedWalls) {
  sortBeside(saved.pairs, saved.pairRolling, sortedPairs,
             [](const SavedSprings::PairSpring& x) { return std::tie(x.a, x.b); });
  sortBeside(saved.walls, saved.wallRolling, sortedWalls,
             [](const SavedSprings::WallSpring& x) { return std::tie(x.particle, x.wall); });
}

void restoreSprings(const particles::ParticleStore& s, const SavedSprings& saved, PairList& pairs, WallList& walls,
                    bool rolling) {
  refill(pairs.spring, pairs.size(), Vec3::Zero());
  refill(walls.spring, walls.wall.size(), Vec3::Zero());
  if (rolling) {
    refill(pairs.rollingSpring, pairs.size(), Vec3::Zero());
    refill(walls.rollingSpring, walls.wall.size(), Vec3::Zero());
  }
  // Per particle, its saved springs (a range, by partner id) merged with its pairs (by partner id too):
  // one search a particle, not one a pair.
  if (!saved.pairs.empty()) {
    const FirstById<SavedSprings::PairSpring> firstSaved(saved.pairs, &SavedSprings::PairSpring::a);
    for (std::size_t i = 0; i + 1 < pairs.start.size(); ++i) {
      std::uint32_t first = pairs.start[i];  // its first pair on the lower id's side: none, no search
      while (first < pairs.start[i + 1] && pairs.entries[first].isSecond()) ++first;
      if (first == pairs.start[i + 1]) continue;
      const ParticleId ia = s.id[i];
      auto it = firstSaved(ia);
      for (std::uint32_t k = first; k < pairs.start[i + 1] && it != saved.pairs.end() && it->a == ia; ++k) {
        const PairSide side = pairs.entries[k];
        if (side.isSecond()) continue;  // the pair's lower id is the partner's: restored from its side
        const std::uint32_t p = side.pair();
        const ParticleId ib = s.id[pairs.b[p]];
        while (it != saved.pairs.end() && it->a == ia && it->b < ib) ++it;
        if (it != saved.pairs.end() && it->a == ia && it->b == ib) {
          pairs.spring[p] = it->spring;
          if (rolling) pairs.rollingSpring[p] = saved.pairRolling[it - saved.pairs.begin()];
        }
      }
    }
  }
  if (!saved.walls.empty()) {
    const FirstById<SavedSprings::WallSpring> firstSaved(saved.walls, &SavedSprings::WallSpring::particle);
    for (std::size_t i = 0; i + 1 < walls.start.size(); ++i) {
      if (walls.start[i] == walls.start[i + 1]) continue;
      const ParticleId id = s.id[i];
      auto it = firstSaved(id);
      for (std::uint32_t k = walls.start[i]; k < walls.start[i + 1]; ++k) {  // by wall index, as saved
        while (it != saved.walls.end() && it->particle == id && it->wall < walls.wall[k]) ++it;
        if (it == saved.walls.end() || it->particle != id) break;
        if (it->wall == walls.wall[k]) {
          walls.spring[k] = it->spring;
          if (rolling) walls.rollingSpring[k] = saved.wallRolling[it - saved.walls.begin()];
        }
      }
    }
  }
}

}  // namespace silodem::contact
