#pragma once
// What the shipped accuracy studies found, as silodem check reports it for a scene: the errors the
// silo-bed studies measured in wall pressure, bulk density and discharge rate against the time step
// and against a softened stiffness, each with the noise the packings alone give. tools/study --shipped
// writes them to share/accuracy.toml.
#include <optional>
#include <string>
#include <vector>

namespace silodem::scene {

struct StudyError {
  double error = 0.0;  // relative, of the mean of the study's packings against its reference
  double noise = 0.0;  // the 95 % half-width the packings alone give
  bool resolved() const { return error > noise; }
};

struct StudySetting {
  std::string label;
  double value = 0.0;  // dt / t_c, or the softening factor f of E/f
  bool reference = false;
  std::vector<std::pair<std::string, StudyError>> errors;  // by metric, in alphabetical order
};

struct Study {
  std::string scene;
  int seeds = 0;
  std::vector<StudySetting> settings;
  // The setting nearest to `value` on a log scale, or nullptr outside [smallest / 2, largest × 2].
  const StudySetting* nearest(double value) const;
};

struct StudyFindings {
  std::string file;
  std::optional<Study> timestep, softening;
};

// share/accuracy.toml, or an InputError naming the file, line and key.
StudyFindings readStudyFindings(const std::string& path);
// `shipped` if it exists (the sources' share/accuracy.toml), else empty.
std::string findStudyFindings(const std::string& shipped);

// "within the packing noise (±10 %)" or "6.7 % ± 3 %".
std::string describe(const StudyError& e);

}  // namespace silodem::scene
