#pragma once
// Internal to the scene module: the parser of one scene file. Its methods are defined by the tables they
// read: parse.cpp (the order of parse(), boxes, the whole-scene checks and the entry points),
// parse_simulation.cpp ([simulation], [output], [output.wall_stress], views), parse_materials.cpp
// ([[material]], [[contact]]), parse_walls.cpp ([[wall]], [silo], [[mesh]]), parse_stages.cpp ([[stage]]:
// the actions, sources and radius distributions, wall switches), parse_create.cpp (create stages) and
// parse_motions.cpp ([[motion]] and the move stage).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "silodem/render/view.hpp"
#include "silodem/scene/scene.hpp"
#include "toml_reader.hpp"

namespace silodem::scene::detail {

inline constexpr const char* kAxis[] = {"x", "y", "z"};

// Whether `a` comes before `b` in the file.
inline bool before(const SourceLocation& a, const SourceLocation& b) {
  return a.line < b.line || (a.line == b.line && a.column < b.column);
}

class SceneParser {
 public:
  SceneParser(const toml::table& root, const std::string& path);

  Scene parse();

 private:
  // parse.cpp
  SourceLocation rootWhere() const;
  std::vector<const toml::table*> tableArray(std::string_view key) const;
  Box readBox(const TableReader& t) const;
  std::string domainText() const;
  void requireInsideDomain(const Box& b, const SourceLocation& where, const std::string& what) const;
  void noteParticleMaterial(int material, const SourceLocation& where, double count);
  void checkContactCoverage() const;
  void checkTimeStep();

  // parse_simulation.cpp
  void parseSimulation(const TableReader& t);
  void parseOutput(const TableReader& t);
  std::optional<std::string> readView(const TableReader& r, render::ViewOptions& view, bool fileRequired) const;
  void parseWallStress();

  // parse_materials.cpp
  void parseMaterial(const TableReader& t);
  std::vector<std::string> materialNames() const;
  int materialIndex(const toml::node& node, const std::string& label) const;
  int materialOf(const TableReader& t, std::string_view key) const;
  void parseContact(const TableReader& t);

  // parse_walls.cpp
  void parseWall(const TableReader& t);
  void checkWallGeometry(const std::vector<Vec3>& v, const SourceLocation& where) const;
  void parseGeneratedWalls();

  // parse_stages.cpp
  void parseStage(const TableReader& t);
  RunAction parseRun(const TableReader& t) const;
  RadiusDistribution parseRadiusDistribution(const TableReader& c) const;
  SourceAction parseSource(const TableReader& c, const SourceLocation& stageWhere);
  SwitchWallsAction parseSwitch(const TableReader& t, std::string_view action) const;
  std::vector<int> wallsNamed(const TableReader& t, std::string_view key) const;

  // parse_sensors.cpp
  void parseSensor(const TableReader& t);

  // parse_motions.cpp
  void parseMotion(const TableReader& t);
  MoveAction parseMove(const TableReader& t);
  void checkMotions();
  void warnOfServoChatter();
  std::vector<bool> motionStarted_;  // by a move stage

  // parse_create.cpp
  CreateAction parseCreate(const TableReader& c, const SourceLocation& stageWhere);
  std::vector<ParticleInit> parseParticleList(const TableReader& c, const SourceLocation& stageWhere);
  LatticeFill parseLattice(const TableReader& c, const SourceLocation& stageWhere);
  RandomFill parseRandom(const TableReader& c, const SourceLocation& stageWhere);

  Source src_;
  TableReader root_;
  Scene scene_;
  SourceLocation dtWhere_;
  const toml::table* wallStressTable_ = nullptr;
  // Per material: how many particles of it the stages create, and where the first are created.
  struct ParticleUse {
    double count = 0;
    SourceLocation first;
  };
  std::vector<ParticleUse> particleUse_;
};

}  // namespace silodem::scene::detail
