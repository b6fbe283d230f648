#pragma once
// Filling a FrameData from particle arrays, the same for a running simulation and for a file.
#include <array>
#include <span>
#include <string>
#include <vector>

#include "silodem/render/render.hpp"

namespace silodem::render {

struct FieldInputs {
  std::span<const Vec3> velocity;
  std::span<const ParticleId> id;
  std::span<const std::int32_t> material;
  std::span<const std::int32_t> contactCount;  // empty: not known
  std::span<const std::int32_t> rank;          // the owning rank of each particle
  std::vector<std::string> materialNames;
  int rankCount = 1;
};

// Sets frame.field (one value per frame.radius entry), fieldLabel and categories for `field`. Throws
// InputError when the inputs lack what the field needs.
void fillField(FrameData& frame, ColorField field, const FieldInputs& inputs);

// The link cells to outline: every cell (this rank's share, by index) or those holding a position.
std::vector<Box> cellBoxes(const Vec3& origin, const Vec3& edge, const std::array<int, 3>& dims, CellStyle style,
                           std::span<const Vec3> positions, int rank, int ranks);

}  // namespace silodem::render
