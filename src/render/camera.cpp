// The camera: its frame from the preset or position and target, and the fit to the bounds of what is shown.
#include <cmath>
#include <numbers>

#include "detail.hpp"
#include "silodem/core/error.hpp"

namespace silodem::render::detail {
namespace {

Vec3 presetForward(Preset preset) {
  switch (preset) {
    case Preset::Front: return Vec3::UnitY();
    case Preset::Side: return -Vec3::UnitX();
    case Preset::Top: return -Vec3::UnitZ();
    case Preset::Iso: return Vec3(-1.0, 1.0, -1.0).normalized();
  }
  return Vec3::UnitY();
}

bool finite(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

}  // namespace

void validate(const ViewOptions& o) {
  constexpr int maxSide = 32768;
  if (o.width < 1 || o.height < 1 || o.width > maxSide || o.height > maxSide)
    throw InputError({}, "the picture's width and height must be between 1 and " + std::to_string(maxSide) +
                             " px (got " + std::to_string(o.width) + " × " + std::to_string(o.height) + ")");
  if (o.projection == Projection::Perspective && !(o.fov > 0.0 && o.fov < 180.0))
    throw InputError({}, "the camera's field of view (fov) must be between 0 and 180 degrees");
  if (!(o.zoom > 0.0) || !std::isfinite(o.zoom)) throw InputError({}, "the camera's zoom must be positive");
  if (o.viewHeight && (!(*o.viewHeight > 0.0) || !std::isfinite(*o.viewHeight)))
    throw InputError({}, "the view height (viewHeight) must be positive");
  if ((o.position && !finite(*o.position)) || (o.target && !finite(*o.target)) || (o.up && !finite(*o.up)))
    throw InputError({}, "the camera's position, target and up must be finite");
  if (o.range && (!std::isfinite((*o.range)[0]) || !std::isfinite((*o.range)[1]) || (*o.range)[0] > (*o.range)[1]))
    throw InputError({}, "the colour range must be two finite numbers, the low one first");
  if (o.forces && (!(o.forceWidth > 0.0) || !std::isfinite(o.forceWidth)))
    throw InputError({}, "the force lines' width (forceWidth) must be positive");
  if (o.forces && o.forceMax && (!(*o.forceMax > 0.0) || !std::isfinite(*o.forceMax)))
    throw InputError({}, "the force of the widest line (forceMax) must be positive");
}

Camera makeCamera(const ViewOptions& o, const Box& bounds) {
  Camera c;
  c.projection = o.projection;
  c.width = o.width;
  c.height = o.height;
  c.cx = 0.5 * o.width;
  c.cy = 0.5 * o.height;

  Vec3 forward;
  if (o.position && o.target) {
    const Vec3 d = *o.target - *o.position;
    const double scale = std::max(o.position->cwiseAbs().maxCoeff(), o.target->cwiseAbs().maxCoeff());
    if (!(d.norm() > 1e-12 * scale))
      throw InputError({}, "the camera's position and target are the same point; move one of them");
    forward = d.normalized();
  } else {
    forward = presetForward(o.preset);
  }
  const Vec3 up = o.up ? *o.up : (o.preset == Preset::Top ? Vec3::UnitY() : Vec3::UnitZ());
  const Vec3 side = forward.cross(up);
  if (!(up.norm() > 0.0) || !(side.norm() > 1e-6 * up.norm()))
    throw InputError({}, "the camera's up vector is parallel to its view direction; give another up");
  c.forward = forward;
  c.right = side.normalized();
  c.up = c.right.cross(c.forward);
  c.lightWorld = (-c.forward + 0.5 * c.up - 0.3 * c.right).normalized();
  c.lightView = Vec3(-0.3, 0.5, -1.0).normalized();

  const Vec3 centre = 0.5 * (bounds.min + bounds.max);
  const double rho = 0.5 * (bounds.max - bounds.min).norm();
  const Vec3 target = o.target.value_or(centre);
  const double small = 1e-6 * rho + 1e-12;
  c.nearZ = std::max(1e-4 * rho, 1e-12);

  if (o.projection == Projection::Parallel) {
    double viewHeight;
    if (o.viewHeight) {
      viewHeight = *o.viewHeight;
    } else {
      double uLo = INFINITY, uHi = -INFINITY, rLo = INFINITY, rHi = -INFINITY;
      for (int k = 0; k < 8; ++k) {
        const Vec3 corner(k & 1 ? bounds.max.x() : bounds.min.x(), k & 2 ? bounds.max.y() : bounds.min.y(),
                          k & 4 ? bounds.max.z() : bounds.min.z());
        const double u = corner.dot(c.up), r = corner.dot(c.right);
        uLo = std::min(uLo, u), uHi = std::max(uHi, u), rLo = std::min(rLo, r), rHi = std::max(rHi, r);
      }
      viewHeight = 1.05 * std::max(uHi - uLo, (rHi - rLo) * o.height / o.width) / o.zoom;
      if (!(viewHeight > 0.0)) viewHeight = 1.0;  // a single point
    }
    c.pixel = viewHeight / o.height;
    c.position = o.position.value_or(target - c.forward * (2.0 * rho + small));
  } else {
    const double halfV = 0.5 * o.fov * std::numbers::pi / 180.0;
    const double halfH = std::atan(std::tan(halfV) * o.width / o.height);
    c.focal = o.zoom * (0.5 * o.height) / std::tan(halfV);
    const double distance = rho > 0.0 ? rho / std::sin(std::min(halfV, halfH)) + small : 1.0;
    c.position = o.position.value_or(target - c.forward * distance);
  }
  return c;
}

}  // namespace silodem::render::detail
