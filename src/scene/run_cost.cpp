#include "silodem/scene/run_cost.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "silodem/core/sphere.hpp"
#include "silodem/scene/lattice.hpp"
#include "silodem/scene/particle_kinds.hpp"
#include "toml_reader.hpp"

namespace silodem::scene {

CostKind costKindOf(const Composition& law) {
  if (!law.friction) return CostKind::Frictionless;
  if (!law.rolling) return CostKind::Friction;
  return law.rollingModel == RollingModel::Epsd ? CostKind::FrictionEpsd : CostKind::FrictionRolling;
}

double CostModel::speedup(int ranks) const {
  if (ranks <= 1) return 1.0;
  return static_cast<double>(ranks) * twoRankSpeedup / 2.0;
}

CostModel readCostModel(const std::string& path) {
  const toml::table root = detail::parseTomlFile(path, "the cost model");
  const detail::Source src(path);
  const detail::TableReader top(src, root, "the cost model");
  top.allowOnly({"measured", "stepping", "ranks", "fixed"});
  CostModel model;
  model.file = path;
  model.measured = top.string("measured");
  const auto stepping = top.subTable("stepping", "[stepping]", "stepping.");
  stepping.allowOnly({costKindNames[0], costKindNames[1], costKindNames[2], costKindNames[3]});
  for (std::size_t k = 0; k < costKindNames.size(); ++k) {
    const auto kind = stepping.subTable(costKindNames[k], std::string("[stepping.") + costKindNames[k] + "]",
                                        std::string("stepping.") + costKindNames[k] + ".");
    kind.allowOnly({"base_us", "per_contact_us", "dense_contacts", "rebuild_us"});
    model.stepping[k] = {kind.positive("base_us", "µs per particle-step"),
                         kind.nonNegative("per_contact_us", "µs per particle-step per contact", 0.0),
                         kind.positive("dense_contacts", "contacts per particle"),
                         kind.positive("rebuild_us", "µs per particle per rebuild")};
  }
  const auto ranks = top.subTable("ranks", "[ranks]", "ranks.");
  ranks.allowOnly({"two_rank_speedup"});
  model.twoRankSpeedup = ranks.positive("two_rank_speedup", "");
  const auto fixed = top.subTable("fixed", "[fixed]", "fixed.");
  fixed.allowOnly({"create_us", "random_create_us", "snapshot_us", "checkpoint_us", "series_row_us", "render_us",
                   "startup_s"});
  model.createMicroseconds = fixed.nonNegative("create_us", "µs per particle", 0.0);
  model.randomCreateMicroseconds = fixed.nonNegative("random_create_us", "µs per particle", 0.0);
  model.snapshotMicroseconds = fixed.nonNegative("snapshot_us", "µs per particle", 0.0);
  model.checkpointMicroseconds = fixed.nonNegative("checkpoint_us", "µs per particle", 0.0);
  model.seriesRowMicroseconds = fixed.nonNegative("series_row_us", "µs per row", 0.0);
  model.renderMicroseconds = fixed.nonNegative("render_us", "µs per particle", 0.0);
  model.startupSeconds = fixed.nonNegative("startup_s", "s", 0.0);
  return model;
}

std::string userCostModelPath() {
  if (const char* config = std::getenv("XDG_CONFIG_HOME"); config && *config)
    return std::string(config) + "/silodem/cost-model.toml";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.config/silodem/cost-model.toml";
  return "";
}

std::string findCostModel(const std::string& shipped) {
  if (const char* chosen = std::getenv("SILODEM_COST_MODEL"); chosen && *chosen) return chosen;
  std::error_code ignored;
  if (const std::string user = userCostModelPath(); !user.empty() && std::filesystem::exists(user, ignored))
    return user;
  return std::filesystem::exists(shipped, ignored) ? shipped : "";
}

namespace {

// Particles present over time as the timeline makes them: created at once, poured at a source's rate
// up to its count (or mass) while later run stages advance time.
struct Pouring {
  double rate = 0.0;   // particles/s
  double left = 0.0;   // still to come
  double fallSpeed = 0.0;  // m/s, how fast its particles arrive: their start speed and a fall through the region
};

double sourceRate(const Scene& scene, const SourceAction& source) {
  if (!source.rateIsMass) return source.rate;
  const double r = 0.5 * (source.radius.min + source.radius.max);
  return source.rate / sphereMass(scene.materials[source.material].density, r);
}

}  // namespace

RunPrediction predictRun(const Scene& scene, const CostModel& model, int ranks, double skin) {
  RunPrediction out;
  const Composition law = compositionOf(scene.contacts);
  const SteppingCost& stepping = model.stepping[static_cast<std::size_t>(costKindOf(law))];
  out.contacts = stepping.denseContacts;
  const double perParticleStep = stepping.at(out.contacts) * 1e-6;  // s on one rank
  const double dt = scene.simulation.dt;
  const double g = scene.simulation.gravity.norm();
  const Output& output = scene.output;
  const bool writes = !output.file.empty();

  double particles = 0.0, time = 0.0;
  std::vector<Pouring> pours;
  double rebuildParticles = 0.0;  // particles times rebuilds forced by pouring
  auto advance = [&](double duration) {
    const auto steps = static_cast<std::int64_t>(std::llround(duration / dt));
    const double span = static_cast<double>(steps) * dt;
    double sum = particles * static_cast<double>(steps);
    for (auto& pour : pours) {
      if (!(pour.left > 0.0)) continue;
      // Linear until the count is reached: the area under min(rate t, left) over the span.
      const double filling = std::min(span, pour.left / pour.rate);
      const double added = pour.rate * filling;
      const double fillSteps = filling / dt;
      sum += 0.5 * added * fillSteps + added * (static_cast<double>(steps) - fillSteps);
      // A source's particles arrive falling: the lists are rebuilt each time one has moved the skin (half
      // of its move is the move all share, half its approach to a bed at rest; rebuild_schedule.hpp).
      if (skin > 0.0) {
        const double rebuilds = filling * pour.fallSpeed / skin;
        out.pourRebuilds += rebuilds;
        rebuildParticles += rebuilds * (particles + 0.5 * added);
      }
      particles += added;
      pour.left -= added;
    }
    out.steps += steps;
    out.particleSteps += sum;
    time += span;
  };

  // How many each source makes: the one count the memory estimate and the time-step estimate use too.
  std::vector<double> made(scene.stages.size(), 0.0);
  forEachParticleKind(scene, [&](const ParticleKind& kind) { made[kind.stage] += static_cast<double>(kind.count); });

  double pictures = 0.0;  // particles drawn
  for (std::size_t k = 0; k < scene.stages.size(); ++k) {
    const auto& stage = scene.stages[k];
    const auto& action = stage.action;
    if (const auto* create = std::get_if<CreateAction>(&action)) {
      double made = 0.0, price = model.createMicroseconds;
      if (const auto* list = std::get_if<std::vector<ParticleInit>>(&create->what)) {
        made = static_cast<double>(list->size());
      } else if (const auto* lattice = std::get_if<LatticeFill>(&create->what)) {
        const auto n = latticeCounts(*lattice);
        made = static_cast<double>(n[0] * n[1] * n[2]);
      } else if (const auto* random = std::get_if<RandomFill>(&create->what)) {
        made = static_cast<double>(random->count);
        price = model.randomCreateMicroseconds;
      }
      particles += made;
      out.creation += made * price * 1e-6;
    } else if (const auto* source = std::get_if<SourceAction>(&action)) {
      const double height = source->region.max.z() - source->region.min.z();
      pours.push_back({sourceRate(scene, *source), made[k],
                       source->velocity.norm() + std::sqrt(2.0 * g * std::max(0.0, height))});
    } else if (const auto* run = std::get_if<RunAction>(&action)) {
      out.upperBound |= run->settledEnergy > 0.0;
      advance(run->duration);
    } else if (std::holds_alternative<RenderAction>(action)) {
      pictures += particles;
    }
  }
  const double speedup = model.speedup(ranks);
  out.stepping = (out.particleSteps * perParticleStep) / speedup;
  out.stepping += rebuildParticles * stepping.rebuild * 1e-6 / speedup;
  if (writes) {
    const double meanParticles = out.steps > 0 ? out.particleSteps / static_cast<double>(out.steps) : particles;
    // At every multiple of the interval from 0 to the end (rounding kept from dropping the last), or,
    // with none given, at the start and the end (a checkpoint only at the end).
    auto count = [&](double every, double without) {
      return every > 0.0 ? std::floor(time / every * (1 + 1e-12)) + 1.0 : without;
    };
    out.output = count(output.snapshotEvery, 2) * meanParticles * model.snapshotMicroseconds * 1e-6 +
                 count(output.checkpointEvery, 1) * meanParticles * model.checkpointMicroseconds * 1e-6;
    if (output.wallStress.bins > 0)
      out.output += count(output.seriesEvery, 2) * model.seriesRowMicroseconds * 1e-6;
    if (output.renderEvery > 0.0) pictures += count(output.renderEvery, 0) * meanParticles;
  }
  out.pictures = pictures * model.renderMicroseconds * 1e-6;
  out.startup = model.startupSeconds;
  return out;
}

}  // namespace silodem::scene
