// What the run hands to the renderer and to snapshots beyond the particle rows: contacts, cells and
// rank domains, from this rank's World.
#include "silodem/core/format.hpp"
#include "silodem/render/frame.hpp"
#include "silodem/run/simulation.hpp"

namespace silodem::run {

io::SnapshotContacts Simulation::snapshotContacts(const contact::ContactRecords& records) const {
  const auto& s = world_.store;
  io::SnapshotContacts c;
  for (const auto& p : records.pairs) {
    c.pairId.push_back({s.id[p.a], s.id[p.b]});
    c.pairPosition.push_back({s.position[p.a], s.position[p.b]});
    c.pairRadius.push_back({s.radius[p.a], s.radius[p.b]});
    c.pairNormalForce.push_back(p.normalForce);
  }
  for (const auto& w : records.walls) {
    c.wallParticleId.push_back(s.id[w.particle]);
    c.wall.push_back(static_cast<std::int32_t>(w.wall));
    c.wallCentre.push_back(s.position[w.particle]);
    c.wallRadius.push_back(s.radius[w.particle]);
    c.wallPoint.push_back(w.point);
    c.wallNormalForce.push_back(w.normalForce);
  }
  return c;
}

io::SnapshotDomains Simulation::snapshotDomains() const {
  const auto& grid = world_.grid;
  io::SnapshotDomains d;
  d.cellOrigin = grid.origin();
  d.cellEdge = grid.edge();
  d.cellDims = {grid.dims()[0], grid.dims()[1], grid.dims()[2]};
  if (!context_.isRoot()) return d;
  auto add = [&](const std::array<int, 3>& first, const std::array<int, 3>& last, int rank) {
    Vec3 lo, hi;
    for (int k = 0; k < 3; ++k) {
      lo[k] = grid.origin()[k] + first[k] * grid.edge()[k];
      hi[k] = grid.origin()[k] + last[k] * grid.edge()[k];
    }
    d.min.push_back(lo);
    d.max.push_back(hi);
    d.rank.push_back(rank);
  };
  if (world_.domains->ranks() == 1) {
    add({0, 0, 0}, grid.dims(), 0);
  } else {
    const auto& owner = world_.domains->rankOfBlock();
    for (std::size_t b = 0; b < owner.size(); ++b) {
      const auto range = world_.domains->cellsOfBlock(b);
      add(range[0], range[1], owner[b]);
    }
  }
  return d;
}

void Simulation::renderPicture(const render::ViewOptions& view, const std::string& path, const SourceLocation& where,
                               const std::string& what) {
  refreshForces();
  const auto& s = world_.store;
  const std::size_t n = s.owned;
  render::FrameData frame;
  frame.position.assign(s.position.begin(), s.position.begin() + n);
  frame.radius.assign(s.radius.begin(), s.radius.begin() + n);
  contact::ContactRecords records;
  const bool needContacts = view.forces || view.color == render::ColorField::Contacts;
  if (needContacts) stepper_->recordContacts(world_, records);
  const std::vector<std::int32_t> owner(view.color == render::ColorField::Rank ? n : 0, context_.rank());
  render::FieldInputs inputs{{s.velocity.data(), n}, {s.id.data(), n}, {s.material.data(), n}, records.count, owner, {},
                             context_.size()};
  for (const auto& m : scene_.materials) inputs.materialNames.push_back(m.name);
  render::fillField(frame, view.color, inputs);
  if (view.forces) {
    for (const auto& p : records.pairs)
      frame.pairLines.push_back({s.position[p.a], s.position[p.b], s.radius[p.a], s.radius[p.b], p.normalForce});
    for (const auto& w : records.walls)
      frame.wallLines.push_back({s.position[w.particle], w.point, s.radius[w.particle], 0.0, w.normalForce});
  }
  for (std::size_t k = 0; k < world_.walls.size(); ++k) {
    const auto& vertices = world_.walls[k].vertices();  // where they are now (moving walls)
    render::FrameData::WallShape shape;
    shape.vertexCount = static_cast<int>(vertices.size());
    for (int v = 0; v < shape.vertexCount; ++v) shape.vertices[v] = vertices[v];
    shape.active = world_.walls[k].active();
    frame.walls.push_back(shape);
  }
  const auto& grid = world_.grid;
  if (view.cells != render::CellStyle::None)
    frame.cells = render::cellBoxes(grid.origin(), grid.edge(), grid.dims(), view.cells, frame.position,
                                    context_.rank(), context_.size());
  if (view.domains) {
    const io::SnapshotDomains d = snapshotDomains();
    for (std::size_t b = 0; b < d.rank.size(); ++b) frame.domains.push_back({{d.min[b], d.max[b]}, d.rank[b]});
  }
  try {
    render::savePicture(path, render::render(view, frame, context_), context_);
  } catch (const InputError& e) {
    throw InputError(where, what + " at t = " + formatNumber(world_.time(), 6) + " s: " + e.what());
  }
}

}  // namespace silodem::run
