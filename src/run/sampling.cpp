// Output during a run: the series rows, the snapshots and the numbered pictures of [output], at the
// steps the output schedule gives.
#include <cstdio>
#include <limits>
#include <tuple>

#include "output_schedule.hpp"
#include "silodem/run/simulation.hpp"
#include "wall_stress_sampler.hpp"

namespace silodem::run {

void Simulation::refreshForces() {
  if (world_.forcesStale || world_.needsRebuild) stepper_->refreshForces(world_);
}

void Simulation::sampleIfDue(bool atEnd) {
  if (!output_) return;
  const std::int64_t step = world_.step;
  const OutputSchedule::Due due = schedule_->due(step, atEnd);
  if (!due.any()) return;
  refreshForces();
  if (due.series) output_->appendSeries(seriesRow());
  if (due.snapshot) writeSnapshot(due.contacts);
  if (due.picture) {
    char number[16];
    std::snprintf(number, sizeof number, "_%06lld.png", static_cast<long long>(step / schedule_->renderInterval()));
    renderPicture(scene_.output.renderView, scene_.output.renderFile + number, scene_.output.where, "[output.render]");
  }
  schedule_->written(due, step);
}

io::SeriesRow Simulation::seriesRow() {
  io::SeriesRow row;
  row.time = world_.time();
  row.step = world_.step;
  row.particleCount = globalParticleCount();
  row.contactCount = context_.sum(world_.contactCount);
  row.kineticEnergy = globalKineticEnergy();
  row.wallForce = world_.globalWallForces();
  row.removedCount = context_.sum(world_.removedCount);
  ExactSum removedMass = world_.removedMass;
  context_.sumExact({&removedMass, 1});
  row.removedMass = removedMass.value();
  for (std::size_t k = 0; k < world_.walls.size(); ++k) {
    const Vec3& n = world_.walls[k].normal();
    const double pressing = -row.wallForce[k].dot(n);
    row.wallNormalForce.push_back(pressing);
    row.wallFrictionForce.push_back(row.wallForce[k] + pressing * n);
  }
  if (stress_->active()) stress_->row(context_, row);
  if (world_.sensors.any()) world_.sensors.row(context_, row);
  if (world_.motions.any()) {
    row.wallDisplacement = world_.motions.displacements(world_.walls);
    for (const auto& servo : world_.motions.servoFigures()) {
      row.servoTarget.push_back(servo.target);
      row.servoForce.push_back(servo.load);
    }
  }
  return row;
}

// The particle fields the field table marks for snapshots, as columns (zeros for a field the scene's
// law does not have).
void Simulation::writeSnapshot(bool withContacts) {
  const auto& s = world_.store;
  io::SnapshotRows rows;
  rows.time = world_.time();
  rows.step = world_.step;
  const std::size_t n = s.owned;
  std::apply(
      [&](const auto&... field) {
        auto add = [&](const auto& f) {
          const auto& column = s.*f.column;
          // snapshots hold no single-precision field (the reference positions are the skin criterion's)
          if constexpr (!std::is_same_v<particles::detail::ValueOf<decltype(column)>, Vec3f>) {
            if (!f.inSnapshots) return;
            const bool present = !f.rotational || s.rotates;
            io::ParticleColumn c = io::ParticleColumn::of(f.name, std::span(column.data(), present ? n : 0));
            c.rows = n;
            if (!present) c.data = nullptr;
            rows.columns.push_back(std::move(c));
          }
        };
        (add(field), ...);
      },
      particles::particleFields);
  rows.rank = context_.rank();
  contact::ContactRecords records;
  io::SnapshotContacts contacts;
  if (withContacts) {
    stepper_->recordContacts(world_, records);
    contacts = snapshotContacts(records);
    rows.contactCount = records.count;
    rows.contacts = &contacts;
  }
  const io::SnapshotDomains domains = snapshotDomains();
  rows.domains = &domains;
  std::vector<std::int32_t> wallActive;
  for (const auto& wall : world_.walls) wallActive.push_back(wall.active() ? 1 : 0);
  rows.wallActive = wallActive;
  std::vector<double> wallVertices;  // a triangle's 4th row NaN, as in /walls/vertices
  if (world_.motions.any())
    for (const auto& wall : world_.walls)
      for (std::size_t k = 0; k < 4; ++k)
        for (int c = 0; c < 3; ++c)
          wallVertices.push_back(k < wall.vertices().size() ? wall.vertices()[k][c]
                                                            : std::numeric_limits<double>::quiet_NaN());
  rows.wallVertices = wallVertices;
  std::vector<double> wallMeanPressure, wallMeanShear;
  if (stress_->active()) stress_->latestWallMeans(wallMeanPressure, wallMeanShear);
  rows.wallMeanPressure = wallMeanPressure;
  rows.wallMeanShear = wallMeanShear;
  output_->writeSnapshot(rows);
}

io::FileHeader Simulation::fileHeader() const {
  io::FileHeader header;
  for (const auto& m : scene_.materials) {
    header.materialNames.push_back(m.name);
    header.materialDensity.push_back(m.density);
  }
  for (const auto& w : scene_.walls) {
    header.wallNames.push_back(w.name);
    header.wallVertices.push_back(w.vertices);
    header.wallMaterial.push_back(w.material);
  }
  for (const auto& c : scene_.contacts) {
    header.contactBetween.push_back({c.materialA, c.materialB});
    header.contactFriction.push_back(c.tangential == scene::TangentialLaw::Cundall ? c.friction : 0.0);
  }
  stress_->describe(header, schedule_->seriesInterval());
  header.movingWalls = world_.motions.any();
  header.servoNames = world_.motions.servoNames();
  world_.sensors.describe(header);
  return header;
}

}  // namespace silodem::run
