// Create stages: a list of particles, a lattice fill or a random fill.
#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "silodem/core/sphere.hpp"
#include "silodem/scene/lattice.hpp"
#include "scene_parser.hpp"

namespace silodem::scene::detail {

namespace {

// The first particle of a list, in list order, whose sphere overlaps an earlier one's, and the earliest
// such one. The particles are binned in cells at least a largest diameter wide, so each meets only its
// neighbours. Touching, to within rounding (1e-9 of the radii, sphere.hpp), is not overlapping.
struct ListOverlap {
  std::size_t later = 0, earlier = 0;
  double distance = 0.0;
};
std::optional<ListOverlap> firstListOverlap(const std::vector<ParticleInit>& ps) {
  double largest = 0.0;
  Vec3 low = ps.front().position, high = low;
  for (const auto& p : ps) {
    largest = std::max(largest, p.radius);
    low = low.cwiseMin(p.position);
    high = high.cwiseMax(p.position);
  }
  // At most 2^20 cells along an axis, so that a cell's coordinates pack into one key.
  constexpr std::int64_t last = (std::int64_t{1} << 20) - 1;
  const double edge = std::max(2.0 * largest, (high - low).maxCoeff() / static_cast<double>(last));
  auto cellOf = [&](const Vec3& x) {
    std::array<std::int64_t, 3> c{};
    for (int k = 0; k < 3; ++k) {
      const double u = (x[k] - low[k]) / edge;
      c[k] = u < static_cast<double>(last) ? static_cast<std::int64_t>(u) : last;  // and NaN (inf / inf)
    }
    return c;
  };
  auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::uint64_t>(x) | static_cast<std::uint64_t>(y) << 20 | static_cast<std::uint64_t>(z) << 40;
  };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const auto c = cellOf(ps[i].position);
    std::optional<ListOverlap> found;
    for (std::int64_t z = c[2] - 1; z <= c[2] + 1; ++z)
      for (std::int64_t y = c[1] - 1; y <= c[1] + 1; ++y)
        for (std::int64_t x = c[0] - 1; x <= c[0] + 1; ++x) {
          if (x < 0 || y < 0 || z < 0 || x > last || y > last || z > last) continue;
          const auto cell = cells.find(key(x, y, z));
          if (cell == cells.end()) continue;
          for (const std::size_t j : cell->second)
            if (spheresOverlap(ps[i].position, ps[i].radius, ps[j].position, ps[j].radius) &&
                (!found || j < found->earlier))
              found = ListOverlap{i, j, (ps[i].position - ps[j].position).norm()};
        }
    if (found) return found;
    cells[key(c[0], c[1], c[2])].push_back(i);
  }
  return std::nullopt;
}

}  // namespace

CreateAction SceneParser::parseCreate(const TableReader& c, const SourceLocation& stageWhere) {
  c.allowOnly({"particles", "lattice", "random", "radius", "material", "velocity", "velocity_spread", "jitter"});
  std::vector<std::string_view> forms;
  for (std::string_view f : {"particles", "lattice", "random"})
    if (c.has(f)) forms.push_back(f);
  std::sort(forms.begin(), forms.end(),
            [&](std::string_view a, std::string_view b) { return before(c.whereKey(a), c.whereKey(b)); });
  if (forms.empty()) src_.fail(c.where(), "create needs one of particles, lattice or random");
  if (forms.size() > 1)
    src_.fail(c.whereKey(forms[1]), "create has both " + std::string(forms[0]) + " and " + std::string(forms[1]) +
                                        "; use one [[stage]] for each");
  CreateAction out;
  if (forms[0] == "particles") {
    const TableReader form(src_, c.table(), "create (particles form)");
    form.allowOnly({"particles"});
    out.what = parseParticleList(c, stageWhere);
  } else if (forms[0] == "lattice") {
    const TableReader form(src_, c.table(), "create (lattice form)");
    form.allowOnly({"lattice", "radius", "material", "velocity", "velocity_spread", "jitter"});
    out.what = parseLattice(form, stageWhere);
  } else {
    const TableReader form(src_, c.table(), "create (random form)");
    form.allowOnly({"random", "radius", "material", "velocity"});
    out.what = parseRandom(form, stageWhere);
  }
  return out;
}

std::vector<ParticleInit> SceneParser::parseParticleList(const TableReader& c, const SourceLocation& stageWhere) {
  const toml::array& list = c.array("particles", "an array of particle tables [{ position, radius, material }, ...]");
  if (list.empty()) c.fail("particles", "particles must list at least one particle");
  std::vector<ParticleInit> particles;
  particles.reserve(list.size());
  std::vector<SourceLocation> positionWhere;
  const Box& domain = scene_.simulation.domain;
  for (const auto& e : list) {
    const auto* table = e.as_table();
    if (!table)
      src_.fail(src_.at(e),
                "each particle must be a table { position, radius, material, ... }, got " + detail::typeName(e));
    const TableReader t(src_, *table, "particle");
    t.allowOnly({"position", "velocity", "angular_velocity", "radius", "material"});
    ParticleInit p;
    p.where = t.where();
    p.position = t.vec3("position", "m");
    if (!domain.contains(p.position))
      t.fail("position", "particle centre " + formatVec(p.position) + " m is outside the domain " + domainText());
    p.velocity = t.vec3("velocity", "m/s", Vec3::Zero());
    p.angularVelocity = t.vec3("angular_velocity", "rad/s", Vec3::Zero());
    p.radius = t.positive("radius", "m");
    p.material = materialOf(t, "material");
    noteParticleMaterial(p.material, stageWhere, 1);
    particles.push_back(std::move(p));
    positionWhere.push_back(t.whereValue("position"));
  }
  if (const auto o = firstListOverlap(particles)) {
    const ParticleInit& a = particles[o->later];
    const ParticleInit& b = particles[o->earlier];
    const double reach = a.radius + b.radius;
    const std::string earlierWhere = b.where.line != a.where.line ? " (" + lineOf(b.where) + ")" : "";
    src_.fail(positionWhere[o->later],
              "particles[" + std::to_string(o->later) + "] overlaps particles[" + std::to_string(o->earlier) + "]" +
                  earlierWhere + ": centres " + formatVec(a.position) + " m and " + formatVec(b.position) + " m are " +
                  formatNumber(o->distance, 6) + " m apart, less than the sum of their radii " +
                  formatNumber(reach, 6) + " m (overlap " + formatNumber(reach - o->distance) +
                  " m); particles may touch but not overlap: place their centres at least the sum of their radii "
                  "apart, or make them smaller");
  }
  return particles;
}

LatticeFill SceneParser::parseLattice(const TableReader& c, const SourceLocation& stageWhere) {
  LatticeFill f;
  f.where = c.where();
  const TableReader box = c.subTable("lattice", "lattice", "lattice.");
  box.allowOnly({"min", "max", "spacing"});
  f.box = readBox(box);
  requireInsideDomain(f.box, c.whereValue("lattice"), "the lattice box");
  f.spacing = box.positive("spacing", "m");
  // Sites as the engine places them (lattice.hpp): one per whole spacing along each axis.
  const auto sites = latticeCounts(f);
  for (int i = 0; i < 3; ++i)
    if (sites[i] == 0)
      box.fail("spacing", "the lattice has no sites: the box is " + formatNumber(f.box.max[i] - f.box.min[i]) +
                              " m wide along " + kAxis[i] + ", less than one spacing " + formatNumber(f.spacing) +
                              " m (sites are at min + (i + 1/2) spacing, one per whole spacing)");
  f.radius = c.positive("radius", "m");
  f.material = materialOf(c, "material");
  f.velocity = c.vec3("velocity", "m/s", Vec3::Zero());
  f.velocitySpread = c.nonNegative("velocity_spread", "m/s", 0.0);
  f.jitter = c.nonNegative("jitter", "m", 0.0);
  // Neighbouring sites can close in by 2 × jitter (each coordinate moves by up to jitter); they must
  // still not overlap. A lattice of one site has no neighbours.
  const int along = sites[0] > 1 ? 0 : sites[1] > 1 ? 1 : sites[2] > 1 ? 2 : -1;
  if (along >= 0 && 2 * (f.radius + f.jitter) > f.spacing) {
    // Sites are numbered along x first, then y, then z: site 1 is site 0's neighbour along `along`.
    const Vec3 first = latticeSite(f, 0, 0, 0);
    const Vec3 second = latticeSite(f, along == 0, along == 1, along == 2);
    const bool jitter = f.jitter > 0;
    c.fail(c.has("jitter") ? "jitter" : "radius",
           "lattice particles would overlap: 2 × (radius + jitter) = " + formatNumber(2 * (f.radius + f.jitter)) +
               " m exceeds lattice.spacing = " + formatNumber(f.spacing) + " m: neighbouring sites 0 at " +
               formatVec(first) + " m and 1 at " + formatVec(second) + " m are " + formatNumber(f.spacing) +
               " m apart, so their particles " + (jitter ? "can overlap by up to " : "overlap by ") +
               formatNumber(2 * (f.radius + f.jitter) - f.spacing) + " m" + (jitter ? " after jitter" : "") +
               "; particles may touch but not overlap: use lattice.spacing >= 2 × (radius + jitter)" +
               (jitter ? ", or a smaller radius or jitter" : ", or a smaller radius"));
  }
  noteParticleMaterial(f.material, stageWhere,
                       static_cast<double>(sites[0]) * static_cast<double>(sites[1]) * static_cast<double>(sites[2]));
  return f;
}

RandomFill SceneParser::parseRandom(const TableReader& c, const SourceLocation& stageWhere) {
  RandomFill f;
  f.where = c.where();
  const TableReader box = c.subTable("random", "random", "random.");
  box.allowOnly({"min", "max", "count"});
  f.box = readBox(box);
  requireInsideDomain(f.box, c.whereValue("random"), "the random box");
  f.count = box.integer("count");
  if (f.count <= 0) box.fail("count", "random.count must be > 0, got " + std::to_string(f.count));
  // The random fill draws its radius uniformly: the fixed and { min, max } forms of a source's radius.
  if (const auto* range = c.find("radius"); range && range->as_table())
    TableReader(src_, *range->as_table(), "radius", "radius.").allowOnly({"min", "max"});
  const RadiusDistribution radius = parseRadiusDistribution(c);
  f.radiusMin = radius.min;
  f.radiusMax = radius.max;
  f.material = materialOf(c, "material");
  f.velocity = c.vec3("velocity", "m/s", Vec3::Zero());
  noteParticleMaterial(f.material, stageWhere, static_cast<double>(f.count));
  return f;
}

}  // namespace silodem::scene::detail
