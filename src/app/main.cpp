// silodem command line: run, check.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "silodem/core/error.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/run/simulation.hpp"
#include "silodem/scene/lattice.hpp"
#include "silodem/scene/parse.hpp"
#include "silodem/scene/timestep.hpp"

namespace {

constexpr int exitRunError = 3;
constexpr int exitInputError = 2;
constexpr int exitInterrupted = 4;  // a signal stopped the run after a checkpoint: resubmit with --restart

void usage() {
  std::fprintf(stderr,
               "usage: silodem run SCENE.toml [--quiet] [--timings] [--restart CHECKPOINT]\n"
               "       silodem check SCENE.toml\n"
               "  run     runs the scene's timeline and writes its output file\n"
               "  check   validates the scene and prints particle count, time-step estimates and memory\n"
               "  --quiet    no progress lines\n"
               "  --timings  a line of cost per particle-step after each run stage\n"
               "  --restart  continue the run from a checkpoint (on any rank count), bit for bit\n"
               "exit status: 0 done, 2 bad input, 3 numerical trouble, 4 stopped by SIGTERM/SIGUSR1 after\n"
               "writing a checkpoint, 1 other errors\n");
}

int check(const silodem::scene::Scene& scene) {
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
  std::printf("impact speed     %.4g m/s (for the Hertz contact time)\n", estimate.characteristicSpeed);
  std::printf("contact time     %.4g s   dt = contact time / %.1f\n", estimate.contactTime, estimate.contactTime / dt);
  std::printf("Rayleigh step    %.4g s   dt = %.3f of it\n", estimate.rayleighStep, dt / estimate.rayleighStep);
  std::printf("stability limit  %.4g s   dt = %.3f of it (%s)\n", estimate.stabilityLimit, dt / estimate.stabilityLimit,
              estimate.limitingContact.c_str());
  // Per particle: state (~170 B with rotation), ~8 candidate pairs of ~60 B (pair, force, torques, spring,
  // two CSR entries), cell grid share. An estimate, stated as such.
  const bool friction = [&] {
    for (const auto& c : scene.contacts)
      if (c.tangential == scene::TangentialLaw::Cundall) return true;
    return false;
  }();
  const double perParticle = friction ? 170.0 + 8 * 104.0 : 110.0 + 8 * 40.0;
  std::printf("memory           about %.1f MiB (%.0f B per particle)\n", particles * perParticle / (1 << 20), perParticle);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace silodem;
  parallel::Environment mpi(&argc, &argv);
  parallel::Context context;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() < 2 || (args[0] != "run" && args[0] != "check")) {
    if (context.isRoot()) usage();
    return exitInputError;
  }
  run::RunOptions options;
  std::string restartFrom;
  for (std::size_t k = 2; k < args.size(); ++k) {
    if (args[k] == "--quiet") options.quiet = true;
    else if (args[k] == "--timings") options.timings = true;
    else if (args[k] == "--restart" && args[0] == "run" && k + 1 < args.size()) restartFrom = args[++k];
    else {
      if (context.isRoot()) {
        std::fprintf(stderr, "silodem: unknown option '%s'\n", args[k].c_str());
        usage();
      }
      return exitInputError;
    }
  }
  try {
    const scene::Scene scene = scene::parseSceneFile(args[1]);
    if (context.isRoot())
      for (const auto& warning : scene.warnings) std::fprintf(stderr, "%s\n", warning.c_str());
    if (args[0] == "check") return context.isRoot() ? check(scene) : 0;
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
