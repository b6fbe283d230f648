#pragma once
// Reading a snapshot of an output file for a picture: each rank reads its own slice of the particle and
// contact rows, so no rank holds them all.
#include <cstdint>
#include <optional>
#include <string>

#include "silodem/parallel/context.hpp"
#include "silodem/render/render.hpp"

namespace silodem::io {

struct SnapshotChoice {
  std::optional<std::int64_t> index;  // -1 is the last
  std::optional<double> time;         // s: the snapshot nearest to it
};

struct RenderSnapshot {
  render::FrameData frame;
  int index = 0;
  double time = 0.0;
  std::int64_t step = 0;
  std::uint64_t particles = 0;  // in the whole snapshot
};

// Collective. Throws InputError naming the file when it cannot be read or lacks what the view needs.
RenderSnapshot readRenderSnapshot(const std::string& path, const SnapshotChoice& choice,
                                  const render::ViewOptions& view, const parallel::Context& context);

}  // namespace silodem::io
