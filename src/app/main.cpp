// silodem command line: run, check, render.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <exception>
#include <string>
#include <vector>

#include "silodem/core/format.hpp"
#include "silodem/core/error.hpp"
#include "silodem/contact/contact_lists.hpp"
#include "silodem/geometry/cell_grid.hpp"
#include "silodem/particles/store.hpp"
#include "silodem/run/world.hpp"
#include "silodem/scene/composition.hpp"
#include "silodem/io/render_snapshot.hpp"
#include "silodem/render/render.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/run/simulation.hpp"
#include "silodem/scene/particle_kinds.hpp"
#include "silodem/scene/parse.hpp"
#include "silodem/scene/run_cost.hpp"
#include "silodem/scene/study_findings.hpp"
#include "silodem/scene/timestep.hpp"
#include "silodem/scene/view_options.hpp"

namespace {

constexpr int exitRunError = 3;
constexpr int exitInputError = 2;
constexpr int exitInterrupted = 4;  // a signal stopped the run after a checkpoint: resubmit with --restart

void usage() {
  std::fprintf(stderr,
               "usage: silodem run SCENE.toml [--set KEY=VALUE ...] [--quiet] [--timings] [--restart CHECKPOINT]\n"
               "       silodem check SCENE.toml [--set KEY=VALUE ...] [--ranks P]\n"
               "       silodem render OUT.h5 [--snapshot K | --time T] [view options] -o PICTURE.png [--timings]\n"
               "  run     runs the scene's timeline and writes its output file\n"
               "  check   validates the scene and prints particle count, time-step estimates, memory and the\n"
               "          expected wall time (on 1 rank and on P ranks, from the cost model tools/calibrate measures)\n"
               "  render  draws a snapshot of an output file (default the last) into a PNG, on any rank count;\n"
               "          view options (as in a scene's render stage, '-' for '_'):\n");
  for (const auto& option : silodem::scene::viewOptions()) {
    const std::string name(option.name);
    std::string spelled = "--";
    for (char c : name) spelled += c == '_' ? '-' : c;
    if (option.flag)
      std::fprintf(stderr, "            %s / --no-%s\n", spelled.c_str(), spelled.substr(2).c_str());
    else
      std::fprintf(stderr, "            %-17s %s\n", spelled.c_str(), std::string(option.accepts).c_str());
  }
  std::fprintf(stderr,
               "  --quiet    no progress lines\n"
               "  --timings  a line of cost per particle-step after each run stage\n"
               "  --restart  continue the run from a checkpoint (on any rank count), bit for bit\n"
               "  --set      change one scene value: simulation.dt=1e-6, material[beads].youngs_modulus=5e5,\n"
               "             contact[0].normal=linear, stage[3].run=0.2 (a TOML value; [[tables]] by index or name)\n"
               "exit status: 0 done, 2 bad input, 3 numerical trouble, 4 stopped by SIGTERM/SIGUSR1 after\n"
               "writing a checkpoint, 1 other errors\n");
}

// Peak memory of one rank holding every particle in a dense bed, from the sizes of the structures the
// run allocates: the particle store, the contact lists at a dense bed's candidate and touching pairs per
// particle, the cell grid, and what the program itself takes. The lists peak either between rebuilds
// (with this step's pair actions) or at a rebuild (the actions freed, the springs saved by id beside the
// new lists), whichever takes more.
struct MemoryEstimate {
  double state = 0, pairs = 0, cells = 0, program = 0;  // bytes
  double skin = 0;                                      // m, the run's neighbour skin
  double total() const { return state + pairs + cells + program; }
  double perParticle(std::int64_t n) const { return n > 0 ? total() / static_cast<double>(n) : 0.0; }
};

MemoryEstimate estimateMemory(const silodem::scene::Scene& scene, std::int64_t particles) {
  using namespace silodem;
  // Candidate pairs (within the default skin, 0.1 d) per particle in box-settle's dense bed, measured
  // (pairs_per_particle in the --timings line: 3.63); a touching lattice has 3.
  constexpr double denseBedPairsPerParticle = 3.6;
  // Touching pairs per particle there, whose springs a rebuild saves (saveSprings at 100,000 beads: 2.28).
  constexpr double denseBedContactsPerParticle = 2.3;
  // Open MPI, HDF5 and the program itself on one rank: the peak RSS less the particles' share, measured
  // with /usr/bin/time -v on 250,000 and 1,000,000 beads (docs/benchmarks.md, tools/memory).
  constexpr double programBytes = 21e6;
  const scene::Composition law = scene::compositionOf(scene.contacts);
  const bool rollingHistory = law.rolling && law.rollingModel == scene::RollingModel::Epsd;
  const bool rollingLimit = law.rolling && law.rollingModel == scene::RollingModel::Spin;
  const double n = static_cast<double>(particles);
  MemoryEstimate m;
  // The store, and per particle the starts of its pair and wall lists.
  m.state = n * static_cast<double>(particles::bytesPerParticle(law.friction) + contact::PairList::bytesPerParticle +
                                    sizeof(std::uint32_t));
  double smallest = std::numeric_limits<double>::infinity(), largest = 0.0;
  scene::forEachParticleKind(scene, [&](const scene::ParticleKind& kind) {
    smallest = std::min(smallest, kind.radiusMin);
    largest = std::max(largest, kind.radiusMax);
  });
  using contact::PairList;
  const bool forceAlone =
      smallest == largest && denseBedPairsPerParticle * n >= static_cast<double>(PairList::forceAloneByDefaultFrom);
  const auto pairBytes =
      static_cast<double>(PairList::bytesPerPair(law.friction, law.friction, rollingHistory, rollingLimit, forceAlone));
  const auto actionBytes =
      static_cast<double>(PairList::actionBytesPerPair(law.friction, rollingHistory, rollingLimit, forceAlone));
  const double savedBytes = law.friction ? static_cast<double>(sizeof(contact::SavedSprings::PairSpring) +
                                                               (rollingHistory ? sizeof(Vec3) : 0))
                                         : 0.0;
  m.pairs = n * std::max(denseBedPairsPerParticle * pairBytes, denseBedPairsPerParticle * (pairBytes - actionBytes) +
                                                                   denseBedContactsPerParticle * savedBytes);
  if (largest > 0.0) {
    m.skin = run::World::skinFor(scene.simulation.skin, smallest, largest);
    const double edge = 2.0 * largest + m.skin;
    const geometry::CellGrid grid(scene.simulation.domain.min, scene.simulation.domain.max, edge);
    m.cells = static_cast<double>(grid.cellCount()) * geometry::CellGrid::bytesPerCell;
  }
  m.program = programBytes;
  return m;
}

std::string formatDuration(double seconds) {
  char text[64];
  if (seconds < 120)
    std::snprintf(text, sizeof text, "%.3g s", seconds);
  else if (seconds < 7200)
    std::snprintf(text, sizeof text, "%.3g min", seconds / 60);
  else
    std::snprintf(text, sizeof text, "%.3g h", seconds / 3600);
  return text;
}

// The expected wall time from the cost model, on one rank and on `ranks`.
void printTimePrediction(const silodem::scene::Scene& scene, int ranks, double skin) {
  using namespace silodem;
  const std::string path = scene::findCostModel(SILODEM_SHARE_DIR "/cost-model.toml");
  if (path.empty()) {
    std::printf("time             no cost model: tools/calibrate measures one on this machine\n");
    return;
  }
  const scene::CostModel model = scene::readCostModel(path);
  const auto one = scene::predictRun(scene, model, 1, skin);
  const char* bound = one.upperBound ? "up to " : "";
  auto line = [&](const scene::RunPrediction& p, int on) {
    std::printf("time             %sabout %s on %d rank%s (stepping %s, pouring's %.3g rebuilds included; creating %s, "
                "output %s, pictures %s, start %s)\n",
                bound, formatDuration(p.total()).c_str(), on, on == 1 ? "" : "s", formatDuration(p.stepping).c_str(),
                p.pourRebuilds, formatDuration(p.creation).c_str(), formatDuration(p.output).c_str(),
                formatDuration(p.pictures).c_str(), formatDuration(p.startup).c_str());
  };
  std::printf("work             %lld steps, %.4g particle-steps at %.2f contacts per particle (the dense bed's; "
              "particles leaving not subtracted%s)\n",
              static_cast<long long>(one.steps), one.particleSteps, one.contacts,
              one.upperBound ? "; until_settled stages at their max_time" : "");
  line(one, 1);
  if (ranks > 1) line(scene::predictRun(scene, model, ranks, skin), ranks);
  std::printf("cost model       %s (%s)\n", path.c_str(), model.measured.c_str());
}

// The silo-bed studies' errors at the scene's dt / t_c (the nearest setting studied) and for softening.
void printStudyFindings(double dtOverContactTime) {
  using namespace silodem;
  const std::string path = scene::findStudyFindings(SILODEM_SHARE_DIR "/accuracy.toml");
  if (path.empty() || !std::isfinite(dtOverContactTime)) return;
  const scene::StudyFindings findings = scene::readStudyFindings(path);
  auto spaced = [](std::string name) {
    for (char& c : name)
      if (c == '_') c = ' ';
    return name;
  };
  if (const auto& study = findings.timestep) {
    const scene::StudySetting* nearest = study->nearest(dtOverContactTime);
    if (!nearest) {
      std::printf("bed errors       dt = t_c/%.3g is outside the time-step study's range: no estimate\n",
                  1.0 / dtOverContactTime);
    } else if (nearest->reference) {
      std::printf("bed errors       dt = t_c/%.3g is at the time-step study's reference (%s): its errors are measured "
                  "against it\n",
                  1.0 / dtOverContactTime, nearest->label.c_str());
    } else {
      for (const auto& [metric, e] : nearest->errors)
        std::printf("%-16s %s at dt = t_c/%.3g (time-step study of a silo bed, its %s, %d packings)\n",
                    spaced(metric).c_str(), scene::describe(e).c_str(), 1.0 / dtOverContactTime,
                    nearest->label.c_str(), study->seeds);
    }
  }
  if (const auto& study = findings.softening)
    for (const auto& setting : study->settings) {
      if (setting.reference) continue;
      std::string line;
      for (const auto& [metric, e] : setting.errors)
        line += (line.empty() ? "" : ", ") + spaced(metric) + " " + scene::describe(e);
      std::printf("softening        E/%g changes (softening study, %d packings): %s\n", setting.value, study->seeds,
                  line.c_str());
    }
  std::printf("studies          %s (docs/accuracy.md)\n", path.c_str());
}

int check(const silodem::scene::Scene& scene, int ranks) {
  using namespace silodem;
  const auto estimate = scene::estimateTimeStep(scene);
  const std::int64_t particles = scene::plannedParticleCount(scene);
  const double dt = scene.simulation.dt;
  std::printf("scene            %s\n", scene.path.c_str());
  std::printf("particles        %lld (created by the timeline)\n", static_cast<long long>(particles));
  std::printf("walls            %zu\n", scene.walls.size());
  for (const auto& group : scene.wallGroups)
    std::printf("  group %-10s %zu walls (activate/deactivate by this name)\n", group.name.c_str(), group.walls.size());
  for (const auto& stage : scene.stages)
    if (const auto* source = std::get_if<scene::SourceAction>(&stage.action)) {
      std::string limit = source->count > 0 ? std::to_string(source->count) + " particles" : "";
      if (source->mass > 0) limit += (limit.empty() ? "" : " or ") + std::to_string(source->mass) + " kg";
      std::printf("source           '%s': %.6g %s, up to %s\n", source->name.c_str(), source->rate,
                  source->rateIsMass ? "kg/s" : "particles/s", limit.c_str());
    }
  static constexpr const char* motionKinds[] = {"velocity", "oscillation", "rotation", "servo"};
  for (std::size_t k = 0; k < scene.motions.size(); ++k) {
    const auto& m = scene.motions[k];
    std::printf("motion           %s: %s of %zu wall(s), %s, up to %.4g m/s (%.2g m per step)\n",
                m.name.empty() ? ("#" + std::to_string(k + 1)).c_str() : m.name.c_str(),
                motionKinds[static_cast<int>(m.kind)], m.walls.size(),
                m.startedByStage ? "started by a move stage" : ("from t = " + formatNumber(m.start, 4) + " s").c_str(),
                m.fastestPoint, m.fastestPoint * dt);
  }
  for (const auto& sensor : scene.sensors)
    std::printf("sensor           %s: a %zu-gon counting what crosses it, %d profile bins\n", sensor.name.c_str(),
                sensor.vertices.size(), sensor.profileBins);
  if (const auto& stress = scene.output.wallStress; stress.bins > 0)
    std::printf("wall stress      %d height bins from z = %.4g to %.4g m%s\n", stress.bins, stress.zMin, stress.zMax,
                stress.mapRows > 0 ? (", load maps of " + std::to_string(stress.mapRows) + " x " +
                                      std::to_string(stress.mapColumns) + " cells a wall").c_str()
                                   : "");
  std::printf("impact speed     %.4g m/s (for the Hertz contact time)\n", estimate.characteristicSpeed);
  std::printf("contact time     %.4g s   dt = contact time / %.1f\n", estimate.contactTime, estimate.contactTime / dt);
  std::printf("Rayleigh step    %.4g s   dt = %.3f of it\n", estimate.rayleighStep, dt / estimate.rayleighStep);
  std::printf("stability limit  %.4g s   dt = %.3f of it (%s)\n", estimate.stabilityLimit, dt / estimate.stabilityLimit,
              estimate.limitingContact.c_str());
  std::printf("dense packing    %.4g s   dt = %.3f of it (%s)\n", estimate.denseLimit, dt / estimate.denseLimit,
              estimate.denseLimitingContact.c_str());
  // The parser refuses a dt above the one-contact limit, so a scene that gets here is inside it.
  if (dt > estimate.denseLimit)
    std::printf("stable range     dt <= %.4g s for one contact, dt <= %.4g s in a dense bed: dt = %.4g s is above "
                "the dense-bed bound (warned)\n",
                estimate.stabilityLimit, estimate.denseLimit, dt);
  else
    std::printf("stable range     dt <= %.4g s for one contact, dt <= %.4g s in a dense bed: dt = %.4g s is inside "
                "both, a margin of %.2f\n",
                estimate.stabilityLimit, estimate.denseLimit, dt, estimate.denseLimit / dt);
  if (std::isfinite(estimate.contactTime))
    std::printf(
        "restitution      expected error about %.2g %% at dt = t_c/%.3g (hkk impact study: %.3g (dt/t_c)^%.2f)\n",
        100 * scene::RestitutionErrorFit::at(dt / estimate.contactTime), estimate.contactTime / dt,
        scene::RestitutionErrorFit::coefficient, scene::RestitutionErrorFit::exponent);
  printStudyFindings(dt / estimate.contactTime);
  const MemoryEstimate memory = estimateMemory(scene, particles);
  std::printf("memory           about %.1f MiB on one rank in a dense bed (%.0f B per particle: %.0f state, %.0f "
              "pairs, %.0f cells; %.0f MiB the program)\n",
              memory.total() / (1 << 20), memory.perParticle(particles), memory.state / std::max<double>(1, particles),
              memory.pairs / std::max<double>(1, particles), memory.cells / std::max<double>(1, particles),
              memory.program / (1 << 20));
  printTimePrediction(scene, ranks, memory.skin);
  return 0;
}

double seconds(std::chrono::steady_clock::time_point from) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count();
}

// silodem render OUT.h5 [--snapshot K | --time T] [view options] -o PICTURE.png [--timings]
int renderCommand(const std::vector<std::string>& args, const silodem::parallel::Context& context) {
  using namespace silodem;
  const auto begin = std::chrono::steady_clock::now();
  const std::string& file = args[1];
  io::SnapshotChoice choice;
  render::ViewOptions view;
  std::string picture;
  bool timings = false, quiet = false;
  auto fail = [](const std::string& message) { throw InputError({}, message); };
  auto number = [&](const std::string& option, const std::string& text) {
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value))
      fail(option + " must be a number, got \"" + text + "\"");
    return value;
  };
  for (std::size_t k = 2; k < args.size(); ++k) {
    const std::string& arg = args[k];
    auto value = [&]() -> const std::string& {
      if (k + 1 >= args.size()) fail(arg + " needs a value");
      return args[++k];
    };
    if (arg == "-o" || arg == "--output") {
      picture = value();
    } else if (arg == "--snapshot") {
      const std::string& text = value();
      const double k = number(arg, text);
      if (k != std::floor(k))
        fail("--snapshot must be a whole number (0 the first, -1 the last), got \"" + text + "\"");
      choice.index = static_cast<std::int64_t>(k);
    } else if (arg == "--time") {
      choice.time = number(arg, value());
    } else if (arg == "--timings") {
      timings = true;
    } else if (arg == "--quiet") {
      quiet = true;
    } else if (arg.rfind("--", 0) == 0) {
      std::string name;
      for (char c : arg.substr(2)) name += c == '-' ? '_' : c;
      bool known = false, isFlag = false, negated = false;
      for (const auto& option : scene::viewOptions()) {
        known = known || name == option.name;
        if (!option.flag) continue;
        if (name == option.name) isFlag = true;
        if (name == "no_" + std::string(option.name)) known = isFlag = negated = true;
      }
      if (!known || isFlag)  // an unknown name gets its error (with the nearest known name) from the table
        scene::applyViewOption(view, negated ? name.substr(3) : name, negated ? "false" : "true", {}, arg);
      else
        scene::applyViewOption(view, name, value(), {}, arg);
    } else {
      fail("unexpected argument '" + arg + "' (options start with --; the picture is -o PICTURE.png)");
    }
  }
  if (choice.index && choice.time) fail("give --snapshot or --time, not both");
  if (picture.empty()) fail("no picture file: give -o PICTURE.png");
  const auto read = std::chrono::steady_clock::now();
  const io::RenderSnapshot snapshot = io::readRenderSnapshot(file, choice, view, context);
  const double readSeconds = context.max(seconds(read));
  render::RenderTimes times;
  const render::Image image = render::render(view, snapshot.frame, context, &times);
  const auto write = std::chrono::steady_clock::now();
  render::savePicture(picture, image, context);
  const double pngSeconds = seconds(write);
  const double draw = context.max(times.draw), composite = context.max(times.composite);
  const double total = context.max(seconds(begin));
  if (context.isRoot() && !quiet)
    std::printf("silodem: snapshot %d of %s (t = %.6g s, %llu particles) drawn into %s (%dx%d) in %.3f s\n",
                snapshot.index, file.c_str(), snapshot.time, static_cast<unsigned long long>(snapshot.particles),
                picture.c_str(), image.width, image.height, total);
  if (context.isRoot() && timings)
    std::printf(
        "render_timing ranks=%d particles=%llu seconds=%.4f read=%.4f draw=%.4f composite=%.4f legend=%.4f "
        "png=%.4f composite_share=%.3f\n",
        context.size(), static_cast<unsigned long long>(snapshot.particles), total, readSeconds, draw, composite,
        times.finish, pngSeconds, total > 0 ? composite / total : 0.0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace silodem;
  parallel::Environment mpi(&argc, &argv);
  parallel::Context context;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() < 2 || (args[0] != "run" && args[0] != "check" && args[0] != "render")) {
    if (context.isRoot()) usage();
    return exitInputError;
  }
  if (args[0] == "render") try {
      return renderCommand(args, context);
    } catch (const InputError& e) {
      if (context.isRoot()) std::fprintf(stderr, "%s%s\n", e.where().file.empty() ? "silodem render: " : "", e.what());
      return exitInputError;
    } catch (const std::exception& e) {
      if (context.isRoot()) std::fprintf(stderr, "silodem render: %s\n", e.what());
      return 1;
    }
  run::RunOptions options;
  std::string restartFrom;
  int checkRanks = 1;
  std::vector<std::string> overrides;
  for (std::size_t k = 2; k < args.size(); ++k) {
    if (args[k] == "--set" && k + 1 < args.size())
      overrides.push_back(args[++k]);
    else if (args[k] == "--quiet")
      options.quiet = true;
    else if (args[k] == "--timings")
      options.timings = true;
    else if (args[k] == "--restart" && args[0] == "run" && k + 1 < args.size())
      restartFrom = args[++k];
    else if (args[k] == "--ranks" && args[0] == "check") {
      const char* given = k + 1 < args.size() ? args[k + 1].c_str() : "";
      char* end = nullptr;
      const long parsed = std::strtol(given, &end, 10);
      if (end == given || *end != '\0' || parsed < 1 || parsed > 1000000) {
        if (context.isRoot())
          std::fprintf(stderr, "silodem check: --ranks takes a whole number of ranks >= 1, not '%s'\n", given);
        return exitInputError;
      }
      checkRanks = static_cast<int>(parsed);
      ++k;
    }
    else {
      if (context.isRoot()) {
        std::fprintf(stderr, "silodem: unknown option '%s'\n", args[k].c_str());
        usage();
      }
      return exitInputError;
    }
  }
  try {
    const scene::Scene scene = scene::parseSceneFile(args[1], overrides);
    if (context.isRoot())
      for (const auto& warning : scene.warnings) std::fprintf(stderr, "%s\n", warning.c_str());
    if (args[0] == "check") return context.isRoot() ? check(scene, checkRanks) : 0;
    run::Simulation simulation(scene, context, options);
    if (!restartFrom.empty()) simulation.restore(restartFrom);
    if (context.isRoot() && !options.quiet)
      std::printf("silodem: %s on %d rank(s), contact law %s%s\n", scene.path.c_str(), context.size(),
                  simulation.lawName(), restartFrom.empty() ? "" : (", restarted from " + restartFrom).c_str());
    simulation.run();
    if (context.isRoot() && !options.quiet && !scene.output.file.empty())
      std::printf("silodem: output in %s\n", scene.output.file.c_str());
    return 0;
  } catch (const run::Interrupted& e) {
    if (context.isRoot()) std::fprintf(stderr, "silodem: %s\n", e.what());
    return exitInterrupted;
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return exitInputError;
  } catch (const RunError& e) {
    std::fprintf(stderr, "silodem: run stopped: %s\n", e.what());
    return exitRunError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "silodem: %s\n", e.what());
    return 1;
  }
}
