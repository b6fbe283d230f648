#include "silodem/render/frame.hpp"

#include <algorithm>

#include "silodem/core/error.hpp"

namespace silodem::render {

void fillField(FrameData& frame, ColorField field, const FieldInputs& in) {
  const std::size_t n = frame.radius.size();
  frame.field.clear();
  frame.categories.clear();
  switch (field) {
    case ColorField::Grey: frame.fieldLabel.clear(); return;
    case ColorField::Speed:
      frame.fieldLabel = "speed [m/s]";
      for (std::size_t i = 0; i < n; ++i) frame.field.push_back(in.velocity[i].norm());
      return;
    case ColorField::Radius:
      frame.fieldLabel = "radius [mm]";
      for (std::size_t i = 0; i < n; ++i) frame.field.push_back(1e3 * frame.radius[i]);
      return;
    case ColorField::Id:
      frame.fieldLabel = "id";
      for (std::size_t i = 0; i < n; ++i) frame.field.push_back(static_cast<double>(in.id[i]));
      return;
    case ColorField::Material:
      frame.fieldLabel = "material";
      frame.categories = in.materialNames;
      for (std::size_t i = 0; i < n; ++i) frame.field.push_back(in.material[i]);
      return;
    case ColorField::Rank:
      if (in.rank.size() != n)
        throw InputError({},
                         "colour by rank needs each particle's owning rank, which this snapshot does not have "
                         "(written by an older silodem); choose another color");
      frame.fieldLabel = "rank";
      for (int r = 0; r < in.rankCount; ++r) frame.categories.push_back("rank " + std::to_string(r));
      for (std::size_t i = 0; i < n; ++i) frame.field.push_back(in.rank[i]);
      return;
    case ColorField::Contacts:
      if (in.contactCount.size() != n)
        throw InputError({},
                         "colour by contacts needs the snapshot's contact_count: set [output] contacts = true "
                         "in the scene and run it again (with contacts_every, draw a snapshot at one of its "
                         "multiples), or choose another color");
      frame.fieldLabel = "contacts";
      for (std::size_t i = 0; i < n; ++i) frame.field.push_back(in.contactCount[i]);
      return;
  }
}

std::vector<Box> cellBoxes(const Vec3& origin, const Vec3& edge, const std::array<int, 3>& dims, CellStyle style,
                           std::span<const Vec3> positions, int rank, int ranks) {
  std::vector<Box> boxes;
  auto box = [&](int x, int y, int z) {
    const Vec3 lo = origin + Vec3(x * edge[0], y * edge[1], z * edge[2]);
    boxes.push_back({lo, lo + edge});
  };
  const std::size_t cells = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
  auto coordinates = [&](std::size_t c) {
    box(static_cast<int>(c % dims[0]), static_cast<int>(c / dims[0] % dims[1]),
        static_cast<int>(c / dims[0] / dims[1]));
  };
  if (style == CellStyle::All) {
    for (std::size_t c = static_cast<std::size_t>(rank); c < cells; c += static_cast<std::size_t>(ranks))
      coordinates(c);
  } else if (style == CellStyle::Occupied) {
    std::vector<std::size_t> occupied;
    for (const Vec3& p : positions) {
      std::array<int, 3> c;
      for (int k = 0; k < 3; ++k) c[k] = std::clamp(static_cast<int>((p[k] - origin[k]) / edge[k]), 0, dims[k] - 1);
      occupied.push_back((static_cast<std::size_t>(c[2]) * dims[1] + c[1]) * dims[0] + c[0]);
    }
    std::sort(occupied.begin(), occupied.end());
    occupied.erase(std::unique(occupied.begin(), occupied.end()), occupied.end());
    for (std::size_t c : occupied) coordinates(c);
  }
  return boxes;
}

}  // namespace silodem::render
