#pragma once
// What a run will cost, predicted before it starts: the scene's timeline (particles created and poured,
// steps, outputs) priced by a cost model that tools/calibrate measures on the user's machine.
#include <array>
#include <cstdint>
#include <string>

#include "silodem/scene/composition.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::scene {

// The stepping cost of one composition on one rank: µs per particle-step = base + perContact × contacts
// per particle (the rebuilds of a bed at rest included); denseContacts is the contacts per particle of
// its calibration bed at rest; rebuild the µs per particle of one rebuild of the contact lists.
struct SteppingCost {
  double base = 0.0;        // µs per particle-step with no contacts
  double perContact = 0.0;  // µs per particle-step per contact per particle
  double denseContacts = 0.0;
  double rebuild = 0.0;     // µs per particle per rebuild
  double at(double contacts) const { return base + perContact * contacts; }
};

// The compositions a cost model prices, by their tangential and rolling parts (the normal law's share is
// a few per cent, docs/running.md "What a run costs").
enum class CostKind { Frictionless, Friction, FrictionRolling, FrictionEpsd };
inline constexpr std::array<const char*, 4> costKindNames = {"frictionless", "friction", "friction_rolling",
                                                            "friction_epsd"};
CostKind costKindOf(const Composition& law);

struct CostModel {
  std::string file;      // where it was read from
  std::string measured;  // when and on what, as tools/calibrate wrote it
  std::array<SteppingCost, 4> stepping;  // by CostKind
  double twoRankSpeedup = 0.0;           // one rank's time over two ranks' on the calibration bed
  double createMicroseconds = 0.0;       // per particle created (lattice or list)
  double randomCreateMicroseconds = 0.0; // per particle of a random fill
  double snapshotMicroseconds = 0.0;     // per particle written into a snapshot
  double checkpointMicroseconds = 0.0;   // per particle written into a checkpoint
  double seriesRowMicroseconds = 0.0;    // per series row with wall stress
  double renderMicroseconds = 0.0;       // per particle drawn into a picture
  double startupSeconds = 0.0;           // reading the scene, MPI and HDF5, before the first stage
  // The speed-up over one rank on P ranks: measured at 2, and for more ranks the same efficiency
  // assumed (an extrapolation: ghosts per particle grow with the rank count at a fixed size).
  double speedup(int ranks) const;
};

// The cost model tools/calibrate wrote, or an InputError naming the file, line and key.
CostModel readCostModel(const std::string& path);

// Where check looks, first found: $SILODEM_COST_MODEL, $XDG_CONFIG_HOME/silodem/cost-model.toml (or
// ~/.config/...), the model shipped in `shipped` (the sources' share/: measured on the developers'
// machine). Empty if none exists.
std::string findCostModel(const std::string& shipped);
std::string userCostModelPath();

struct RunPrediction {
  std::int64_t steps = 0;
  double particleSteps = 0.0;   // summed over the steps, as particles are created and poured
  bool upperBound = false;      // an until_settled stage counted at its max_time
  double contacts = 0.0;        // contacts per particle assumed: the composition's dense bed
  double pourRebuilds = 0.0;    // rebuilds forced by falling particles
  double stepping = 0.0;        // s on the given ranks, pouring's rebuilds included
  double creation = 0.0, output = 0.0, pictures = 0.0, startup = 0.0;  // s
  double total() const { return stepping + creation + output + pictures + startup; }
};

// Particles are counted as the timeline makes them (a source at its rate up to its count or mass) and
// never as leaving (a discharge is priced full), each with the dense bed's contacts. While a source
// pours, its particles arrive at their start speed plus a fall through the source's region, and the
// lists are rebuilt each time they have fallen the skin (m): the rebuilds that make pouring cost.
RunPrediction predictRun(const Scene& scene, const CostModel& model, int ranks, double skin);

}  // namespace silodem::scene
