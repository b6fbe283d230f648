#include "silodem/run/flow_sensors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "saved_state.hpp"

namespace silodem::run {

void FlowSensors::setUp(const scene::Scene& scene) {
  sensors_.clear();
  offsets_.clear();
  profileBins_ = 0;
  std::size_t sums = 0, counts = 0;
  for (const auto& spec : scene.sensors) {
    Sensor s{spec.name, geometry::Wall(spec.vertices, -1, false), Vec3::Zero()};
    s.across = (spec.vertices[1] - spec.vertices[0]).normalized();
    double lo = INFINITY, hi = -INFINITY;
    for (const Vec3& v : spec.vertices) {
      lo = std::min(lo, (v - spec.vertices[0]).dot(s.across));
      hi = std::max(hi, (v - spec.vertices[0]).dot(s.across));
    }
    s.acrossMin = lo;
    s.bins = spec.profileBins;
    s.binsPerMetre = spec.profileBins / (hi - lo);
    offsets_.push_back(sums);
    sums += perSensor + 2 * static_cast<std::size_t>(s.bins);
    counts += 2 + static_cast<std::size_t>(s.bins);
    profileBins_ = std::max(profileBins_, s.bins);
    sensors_.push_back(std::move(s));
  }
  sums_.assign(sums, ExactSum{});
  crossings_.assign(counts, 0);
  totalMass_.assign(sensors_.size(), ExactSum{});
}

void FlowSensors::clearInterval() {
  for (auto& s : sums_) s = ExactSum{};
  std::fill(crossings_.begin(), crossings_.end(), 0);
}

void FlowSensors::beforeDrift(const particles::ParticleStore& s) {
  const std::size_t n = s.owned;
  upstream_.resize(sensors_.size() * n);
  for (std::size_t k = 0; k < sensors_.size(); ++k) {
    const geometry::Wall& plane = sensors_[k].polygon;
    for (std::size_t i = 0; i < n; ++i) upstream_[k * n + i] = plane.heightAbove(s.position[i]) > 0.0;
  }
}

void FlowSensors::afterDrift(const particles::ParticleStore& s, double dt) {
  const std::size_t n = s.owned;
  std::size_t countAt = 0;
  for (std::size_t k = 0; k < sensors_.size(); ++k) {
    const Sensor& sensor = sensors_[k];
    const geometry::Wall& plane = sensor.polygon;
    const double tolerance = 1e-9 * plane.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double after = plane.heightAbove(s.position[i]);
      const bool wasUpstream = upstream_[k * n + i] != 0, isUpstream = after > 0.0;
      if (wasUpstream == isUpstream) continue;
      // Where the centre's path met the plane (the drift was a straight step of v dt).
      const Vec3& v = s.velocity[i];
      const double before = after - v.dot(plane.normal()) * dt;
      const double t = before != after ? before / (before - after) : 0.0;
      const Vec3 at = s.position[i] - (1.0 - t) * dt * v;
      if (!plane.contains(at - plane.heightAbove(at) * plane.normal(), tolerance)) continue;
      const double m = s.mass(i);
      ExactSum* sums = &sums_[offset(k)];
      if (wasUpstream) {
        sums[0].add(m);
        for (int c = 0; c < 3; ++c) sums[2 + c].add(v[c]);
        ++crossings_[countAt];
        totalMass_[k].add(m);
        const int bin = std::clamp(
            static_cast<int>(((at - plane.vertices()[0]).dot(sensor.across) - sensor.acrossMin) * sensor.binsPerMetre), 0,
            sensor.bins - 1);
        sums[perSensor + 2 * bin].add(m);
        sums[perSensor + 2 * bin + 1].add(-v.dot(plane.normal()));
        ++crossings_[countAt + 2 + bin];
      } else {
        sums[0].add(-m);
        sums[1].add(m);
        ++crossings_[countAt + 1];
        totalMass_[k].add(-m);
      }
    }
    countAt += 2 + sensor.bins;
  }
}

void FlowSensors::row(const parallel::Context& context, io::SeriesRow& row) {
  context.sumExact(sums_);
  context.sumInPlace(crossings_);
  std::vector<ExactSum> totals = totalMass_;
  context.sumExact(totals);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t countAt = 0;
  for (std::size_t k = 0; k < sensors_.size(); ++k) {
    ExactSum* sums = &sums_[offset(k)];
    const std::int64_t forward = crossings_[countAt], back = crossings_[countAt + 1];
    row.sensorMass.push_back(sums[0].value());
    row.sensorTotalMass.push_back(totals[k].value());
    row.sensorCrossings.insert(row.sensorCrossings.end(), {forward, back});
    for (int c = 0; c < 3; ++c)
      row.sensorVelocity.push_back(forward > 0 ? sums[2 + c].value() / static_cast<double>(forward) : nan);
    for (int b = 0; b < sensors_[k].bins; ++b) {
      const std::int64_t inBin = crossings_[countAt + 2 + b];
      row.sensorProfileMass.push_back(sums[perSensor + 2 * b].value());
      row.sensorProfileSpeed.push_back(inBin > 0 ? sums[perSensor + 2 * b + 1].value() / static_cast<double>(inBin)
                                                 : nan);
    }
    row.sensorProfileMass.resize(row.sensorProfileMass.size() + (profileBins_ - sensors_[k].bins), nan);
    row.sensorProfileSpeed.resize(row.sensorProfileSpeed.size() + (profileBins_ - sensors_[k].bins), nan);
    countAt += 2 + sensors_[k].bins;
  }
  // The interval's sums are now everyone's: root keeps none of them either.
  clearInterval();
}

void FlowSensors::describe(io::FileHeader& header) const {
  for (const auto& s : sensors_) {
    header.sensorNames.push_back(s.name);
    std::vector<Vec3> vertices(s.polygon.vertices().begin(), s.polygon.vertices().end());
    vertices.resize(4, Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
    header.sensorVertices.insert(header.sensorVertices.end(), vertices.begin(), vertices.end());
    header.sensorAcross.push_back(s.across);
  }
  header.sensorProfileBins = profileBins_;
  for (const auto& s : sensors_)
    for (int b = 0; b <= profileBins_; ++b)
      header.sensorProfileEdges.push_back(b <= s.bins ? s.acrossMin + b / s.binsPerMetre
                                                      : std::numeric_limits<double>::quiet_NaN());
}

namespace {

std::vector<std::int64_t> limbsOf(std::vector<ExactSum> sums, const parallel::Context& context) {
  context.sumExact(sums);
  std::vector<std::int64_t> limbs;
  for (auto& sum : sums) limbs.insert(limbs.end(), sum.raw().begin(), sum.raw().end());
  return limbs;
}

void restoreLimbs(const std::vector<std::int64_t>& limbs, std::vector<ExactSum>& sums, bool root,
                  const char* what) {
  if (limbs.size() != sums.size() * ExactSum::limbs) throw CheckpointMismatch(std::string("its ") + what + " differ");
  for (auto& s : sums) s = ExactSum{};
  if (root)
    for (std::size_t k = 0; k < sums.size(); ++k)
      std::copy_n(limbs.begin() + k * ExactSum::limbs, ExactSum::limbs, sums[k].raw().begin());
}

}  // namespace

void FlowSensors::save(io::CheckpointWriter& out, const parallel::Context& context) const {
  if (!any()) return;
  out.global("sensor_sums_limbs", limbsOf(sums_, context));
  out.global("sensor_total_limbs", limbsOf(totalMass_, context));
  std::vector<std::int64_t> crossings = crossings_;
  context.sumInPlace(crossings);
  out.global("sensor_crossings", crossings);
}

void FlowSensors::restore(const io::CheckpointReader& in, bool root) {
  if (!any()) return;
  restoreLimbs(in.integers("sensor_sums_limbs"), sums_, root, "flow sensors");
  restoreLimbs(in.integers("sensor_total_limbs"), totalMass_, root, "flow sensors");
  const auto crossings = in.integers("sensor_crossings");
  if (crossings.size() != crossings_.size()) throw CheckpointMismatch("its flow sensors differ");
  for (std::size_t k = 0; k < crossings.size(); ++k) crossings_[k] = root ? crossings[k] : 0;
}

}  // namespace silodem::run
