// bench_laws: the cost per particle-step of each contact law on one settled bed of spheres in a closed
// box, to show that a scene without friction does not pay for friction (docs/bench-laws.md).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "silodem/parallel/context.hpp"
#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define SILODEM_BENCH_CALLGRIND 1
#endif

namespace silodem::bench {
namespace {

// jobs/box-settle.toml: d = 6 mm on a lattice of a = 6.3 mm, dt = 1e-5 s, 25 layers in a box 40a high.
constexpr double kSpacing = 0.0063;
constexpr double kRadius = 0.003;
constexpr double kDt = 1e-5;
constexpr int kLayers = 25;
constexpr int kBoxHeight = 40;  // in lattice spacings
// A frictionless bed creeps for a long time after the collapse (~0.1 s) while it compacts towards
// Z ≈ 6; by 0.3 s, with 10 × the normal damping, it rebuilds its lists only every ~200–300 steps.
constexpr double kSettleTime = 0.3;      // s
constexpr double kSettleDamping = 10.0;  // × γn, for the settling run only
constexpr double kRelaxTime = 0.02;      // s: each law adjusts the shared bed to its own overlaps
constexpr std::int64_t kStepsPerIteration = 50;
constexpr const char* kPrefix = "laws/";  // of the benchmark names
constexpr int kCallgrindIterations = 10;  // fixed under valgrind, so that each benchmark runs once

struct Variant {
  const char* name;
  scene::NormalLaw normal;
  bool friction;
};

constexpr Variant kHkkNone{"hkk+none", scene::NormalLaw::Hkk, false};
constexpr Variant kVariants[] = {
    kHkkNone,
    {"hkk+cundall", scene::NormalLaw::Hkk, true},
    {"hertz+none", scene::NormalLaw::Hertz, false},
    {"linear+cundall", scene::NormalLaw::Linear, true},
};
// The shared bed is settled without friction: it is then in equilibrium for every variant (friction only
// adds resistance), so all variants time the same contacts. A bed settled with friction (Z ≈ 5) would
// slump once friction is taken away, and the frictionless variants would time a rearranging bed.
constexpr Variant kSettleLaw = kHkkNone;

// Constants of one material pair (bead–bead or bead–wall); see jobs/box-settle.toml for their derivation.
struct PairConstants {
  double hkkDamping;           // γn for e = 0.87 at 0.5 m/s [kg m^-1/2 s^-1]
  double linearStiffness;      // N/m: the Hertz secant stiffness kn √δ at the dense bed's mean overlap δ
  double linearDamping;        // kg/s: e = 0.87, damping ratio 0.0443, γn = 2 · 0.0443 √(kn m*)
  double tangentialStiffness;  // N/m, as box-settle
};
constexpr PairConstants kBeadBead{3.886, 650.0, 0.0194, 800.0};   // δ = 2.1e-5 m, m* = 7.351e-5 kg
constexpr PairConstants kBeadWall{6.314, 960.0, 0.0333, 1200.0};  // δ = 2.3e-5 m, m* = 1.470e-4 kg
constexpr double kFriction = 0.3;

// nx × ny sites per layer, nx : ny ≈ 5 : 4, so that N = 8000 gives 20 × 16 and 32000 gives 40 × 32.
struct Footprint {
  int nx = 0, ny = 0;
  std::string key() const { return std::to_string(nx) + "x" + std::to_string(ny); }
};

Footprint footprintFor(std::int64_t particles) {
  const double perLayer = static_cast<double>(particles) / kLayers;
  Footprint f;
  f.ny = std::max(1, static_cast<int>(std::lround(std::sqrt(perLayer * 0.8))));
  f.nx = std::max(1, static_cast<int>(std::lround(perLayer / f.ny)));
  return f;
}

void addLaw(scene::Scene& s, int a, int b, const Variant& v, const PairConstants& k) {
  const double damping = v.normal == scene::NormalLaw::Hkk      ? k.hkkDamping
                         : v.normal == scene::NormalLaw::Linear ? k.linearDamping
                                                                : 0.0;
  scene::Contact& c = testing::addContact(s, a, b, v.normal, damping);
  if (v.normal == scene::NormalLaw::Linear) c.normalStiffness = k.linearStiffness;
  if (v.friction) testing::addFriction(c, k.tangentialStiffness, 0.0, kFriction);
}

// The box and the laws, no particles: the same for every variant but the contact table.
scene::Scene boxScene(const Footprint& f, const Variant& v, double dampingFactor = 1.0) {
  const Vec3 hi(f.nx * kSpacing, f.ny * kSpacing, kBoxHeight * kSpacing);
  // 5 mm beyond the walls, so that no particle touching a wall is taken for one leaving the domain
  auto s = testing::emptyScene(kDt, Vec3::Constant(-0.005), hi + Vec3::Constant(0.005), Vec3(0, 0, -9.81));
  s.simulation.skin = 0.0006;
  const int beads = testing::addMaterial(s, "beads", 1300.0, 5.0e6, 0.3);
  const int wall = testing::addMaterial(s, "wall", 1300.0, 5.0e6, 0.3);
  addLaw(s, beads, beads, v, kBeadBead);
  addLaw(s, beads, wall, v, kBeadWall);
  for (auto& c : s.contacts) c.normalDamping *= dampingFactor;
  testing::addBox(s, wall, Vec3::Zero(), hi);
  return s;
}

// Built in place: copying a Stage's variant trips GCC 12's -Wmaybe-uninitialized.
template <class Action>
void addStage(scene::Scene& s, Action action) {
  s.stages.emplace_back().action.template emplace<Action>(std::move(action));
}

void runAllStages(run::Simulation& sim, std::size_t stages) {
  for (std::size_t k = 0; k < stages; ++k) sim.executeStage(k);
}

double coordination(const run::World& w) {
  // A pair contact counts for both its particles, as in `silodem run --timings`.
  return static_cast<double>(w.contactCount + w.pairContactCount) / static_cast<double>(w.store.owned);
}

template <class T>
double capacityBytes(const std::vector<T>& v) {
  return static_cast<double>(v.capacity() * sizeof(T));
}

// Settled beds (one per footprint) and the simulations prepared from them (one per variant and
// footprint), built on first use, outside any timed region, and kept for the repetitions.
class Beds {
 public:
  explicit Beds(const parallel::Context& context) : context_(context) {}

  run::Simulation& prepared(const Variant& v, const Footprint& f) {
    auto& sim = simulations_[std::string(v.name) + "/" + f.key()];
    if (!sim) {
      auto s = boxScene(f, v);
      addStage(s, scene::CreateAction{settled(f)});
      addStage(s, scene::RunAction{kRelaxTime});
      sim = std::make_unique<run::Simulation>(s, context_, run::RunOptions{.quiet = true});
      runAllStages(*sim, s.stages.size());
      report("relaxed", *sim, kRelaxTime);
    }
    return *sim;
  }

 private:
  const std::vector<scene::ParticleInit>& settled(const Footprint& f) {
    auto& bed = beds_[f.key()];
    if (bed.empty()) {
      auto s = boxScene(f, kSettleLaw, kSettleDamping);
      scene::LatticeFill fill;
      fill.box = {Vec3::Zero(), Vec3(f.nx * kSpacing, f.ny * kSpacing, kLayers * kSpacing)};
      fill.spacing = kSpacing;
      fill.radius = kRadius;
      fill.material = 0;
      fill.velocitySpread = 0.1;  // m/s, breaks the lattice's symmetry as in box-settle
      addStage(s, scene::CreateAction{fill});
      addStage(s, scene::RunAction{kSettleTime});
      run::Simulation sim(s, context_, run::RunOptions{.quiet = true});
      runAllStages(sim, s.stages.size());
      report("settled (10 x normal damping)", sim, kSettleTime);
      const auto& store = sim.world().store;
      // At rest: the bed's kinetic energy is negligible, and starting every variant from rest keeps
      // them identical.
      for (std::size_t i = 0; i < store.owned; ++i)
        bed.push_back(testing::particle(store.position[i], Vec3::Zero(), store.radius[i], store.material[i]));
    }
    return bed;
  }

  static void report(const char* what, const run::Simulation& sim, double duration) {
    const auto& w = sim.world();
    std::fprintf(stderr, "bench_laws: %s %zu spheres with %s for %g s: KE %.3g J, %.3f contacts per particle\n", what,
                 w.store.owned, sim.lawName(), duration, w.kineticEnergy(), coordination(w));
  }

  const parallel::Context& context_;
  std::map<std::string, std::vector<scene::ParticleInit>> beds_;
  std::map<std::string, std::unique_ptr<run::Simulation>> simulations_;
};

Beds* gBeds = nullptr;

void lawBenchmark(benchmark::State& state, Variant v) {
  run::Simulation& sim = gBeds->prepared(v, footprintFor(state.range(0)));
  const run::World& w = sim.world();
  const double n = static_cast<double>(w.store.owned);  // one rank: no ghosts
  const std::int64_t rebuildsBefore = w.rebuildCount;
  const run::PhaseTimes before = w.times;
  double contacts = 0.0;
#ifdef SILODEM_BENCH_CALLGRIND
  // No-ops outside valgrind. Under `valgrind --tool=callgrind --instr-atstart=no` only the timed steps
  // are counted, and each benchmark's counts go to a file of their own.
  CALLGRIND_START_INSTRUMENTATION;
#endif
  for (auto _ : state) {
    sim.advanceSteps(kStepsPerIteration);
    contacts += coordination(w);
  }
#ifdef SILODEM_BENCH_CALLGRIND
  CALLGRIND_STOP_INSTRUMENTATION;
#endif
  const double iterations = static_cast<double>(state.iterations());
  const double steps = iterations * kStepsPerIteration;
#ifdef SILODEM_BENCH_CALLGRIND
  if (RUNNING_ON_VALGRIND) {
    const std::string label = std::string(v.name) + "/" + std::to_string(state.range(0));
    CALLGRIND_DUMP_STATS_AT(label.c_str());
    std::fprintf(stderr, "bench_laws: callgrind dump '%s': %.0f particle-steps (Ir / this = Ir per particle-step)\n",
                 label.c_str(), steps * n);
  }
#endif

  const auto& pairs = w.pairs;
  const auto& walls = w.wallContacts;
  const double history = capacityBytes(pairs.spring) + capacityBytes(walls.spring);
  const double lists = history + capacityBytes(pairs.a) + capacityBytes(pairs.b) +
                       capacityBytes(pairs.force) + capacityBytes(pairs.lever) + capacityBytes(pairs.action) +
                       capacityBytes(pairs.rollingLimit) + capacityBytes(pairs.rollingSpring) +
                       capacityBytes(pairs.touching) + capacityBytes(pairs.start) + capacityBytes(pairs.entries) +
                       capacityBytes(walls.start) + capacityBytes(walls.wall);
  const auto& p = w.store;
  const double store = capacityBytes(p.id) + capacityBytes(p.position) + capacityBytes(p.velocity) +
                       capacityBytes(p.radius) + capacityBytes(p.material) +
                       capacityBytes(p.force) + capacityBytes(p.angularVelocity) +
                       capacityBytes(p.torque) + capacityBytes(p.positionAtRebuild);

  using C = benchmark::Counter;
  state.counters["particles"] = n;
  // 1e-6 · particle-steps per iteration, as an inverted rate: wall µs per particle-step.
  state.counters["us_per_particle_step"] = C(1e-6 * n * kStepsPerIteration, C::kIsIterationInvariantRate | C::kInvert);
  state.counters["contacts_per_particle"] = iterations > 0 ? contacts / iterations : 0.0;
  state.counters["contact_bytes_per_particle"] = lists / n;
  state.counters["history_bytes_per_particle"] = history / n;
  state.counters["particle_bytes_per_particle"] = store / n;
  state.counters["rebuilds_per_1000_steps"] =
      steps > 0 ? 1000.0 * static_cast<double>(w.rebuildCount - rebuildsBefore) / steps : 0.0;
  // The solver's own phase clocks (as in `silodem run --timings`): force passes, list rebuilds, and the
  // two half-kicks with the drift; the total above includes what they leave out.
  const double perStep = steps > 0 ? 1e6 / (steps * n) : 0.0;
  state.counters["force_us"] = (w.times.force - before.force) * perStep;
  state.counters["neighbour_us"] = (w.times.neighbour - before.neighbour) * perStep;
  state.counters["integrate_us"] = (w.times.integrate - before.integrate) * perStep;
}

// The console output, then a summary with plain decimals (the console prints 0.12 as "120m") and the
// ratio of each law's cost to hkk+none at the same size.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  using ConsoleReporter::ConsoleReporter;

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& r : runs) {
      if (r.error_occurred) continue;
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.run_type == Run::RT_Aggregate && !median) continue;
      const Key key{r.run_name.function_name, r.run_name.args};
      if (!rows_.contains(key)) order_.push_back(key);
      Row& row = rows_[key];
      if (row.median && !median) continue;
      row.median = median;
      row.counters = r.counters;
    }
  }

  void Finalize() override {
    if (rows_.empty()) return;
    auto& out = GetOutputStream();
    char line[320];
    std::snprintf(line, sizeof line, "\n%-22s %9s %10s %9s %9s %9s %9s %12s %12s %10s\n", "law/size", "particles",
                  "us/p-step", "/hkk+none", "force us", "/hkk+none", "contacts", "contact B/p", "history B/p",
                  "rebuild/1k");
    out << line;
    // By size, then in the order the laws ran.
    std::stable_sort(order_.begin(), order_.end(),
                     [](const Key& l, const Key& r) { return std::stoll(l.second) < std::stoll(r.second); });
    for (const auto& key : order_) {
      const Row& row = rows_.at(key);
      const auto reference = rows_.find({kPrefix + std::string(kHkkNone.name), key.second});
      auto ratio = [&](const char* counter) {
        const double base = reference == rows_.end() ? 0.0 : value(reference->second, counter);
        char text[32] = "-";
        if (base > 0) std::snprintf(text, sizeof text, "%.3f", value(row, counter) / base);
        return std::string(text);
      };
      std::snprintf(line, sizeof line, "%-22s %9.0f %10.4f %9s %9.4f %9s %9.3f %12.1f %12.1f %10.2f%s\n",
                    (key.first.substr(std::strlen(kPrefix)) + "/" + key.second).c_str(), value(row, "particles"),
                    value(row, "us_per_particle_step"), ratio("us_per_particle_step").c_str(), value(row, "force_us"),
                    ratio("force_us").c_str(), value(row, "contacts_per_particle"),
                    value(row, "contact_bytes_per_particle"), value(row, "history_bytes_per_particle"),
                    value(row, "rebuilds_per_1000_steps"), row.median ? "  (median)" : "");
      out << line;
    }
    out.flush();
  }

 private:
  struct Row {
    bool median = false;
    benchmark::UserCounters counters;
  };
  static double value(const Row& row, const char* name) {
    const auto it = row.counters.find(name);
    return it == row.counters.end() ? 0.0 : it->second.value;
  }
  using Key = std::pair<std::string, std::string>;  // (family, argument: the size)
  std::map<Key, Row> rows_;
  std::vector<Key> order_;
};

}  // namespace
}  // namespace silodem::bench

int main(int argc, char** argv) {
  using namespace silodem;
  parallel::Environment mpi(&argc, &argv);
  parallel::Context context;
  if (context.size() != 1) {
    if (context.isRoot()) std::fprintf(stderr, "bench_laws: run it on one rank (without mpiexec)\n");
    return 1;
  }
  // Our summary only replaces the console format; --benchmark_format=json|csv keeps the library's.
  bool console = true;
  for (int k = 1; k < argc; ++k)
    if (std::strncmp(argv[k], "--benchmark_format=", 19) == 0 && std::strcmp(argv[k] + 19, "console") != 0)
      console = false;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  bench::Beds beds(context);
  bench::gBeds = &beds;
  bool underValgrind = false;
#ifdef SILODEM_BENCH_CALLGRIND
  underValgrind = RUNNING_ON_VALGRIND;
#endif
  for (const auto& v : bench::kVariants) {
    auto* b = benchmark::RegisterBenchmark((bench::kPrefix + std::string(v.name)).c_str(), bench::lawBenchmark, v)
                  ->Arg(8000)
                  ->Arg(32000)
                  ->UseRealTime()
                  ->Unit(benchmark::kMillisecond);
    // Without a fixed count the library would probe with 1, then more iterations: one dump per probe.
    if (underValgrind) b->Iterations(bench::kCallgrindIterations);
  }

  if (console) {
    bench::SummaryReporter reporter(isatty(STDOUT_FILENO) ? benchmark::ConsoleReporter::OO_ColorTabular
                                                          : benchmark::ConsoleReporter::OO_Tabular);
    benchmark::RunSpecifiedBenchmarks(&reporter);
  } else {
    benchmark::RunSpecifiedBenchmarks();
  }
  benchmark::Shutdown();
  bench::gBeds = nullptr;
  return 0;  // beds, holding the simulations, go before MPI does
}
