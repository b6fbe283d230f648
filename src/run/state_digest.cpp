#include "state_digest.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numeric>
#include <string>

namespace silodem::run {

namespace {

struct Digest {
  std::uint64_t value = 1469598103934665603ull;  // FNV-1a, 64 bits
  void add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < size; ++k) value = (value ^ bytes[k]) * 1099511628211ull;
  }
  void add(const Vec3& v) { add(v.data(), 3 * sizeof(double)); }
  template <class T>
  void add(const T& x) {
    add(&x, sizeof x);
  }
};

// The arguments with their folders left out, so that two checkouts (and temporary folders) compare.
std::string commandLine() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string text, argument;
  for (char c; in.get(c);) {
    if (c != '\0') {
      argument += c;
      continue;
    }
    text += argument.substr(argument.find_last_of('/') + 1) + " ";
    argument.clear();
  }
  return text;
}

}  // namespace

void appendStateDigest(const World& world) {
  const char* path = std::getenv("SILODEM_STATE_DIGEST");
  if (!path || !*path) return;
  const auto& s = world.store;
  std::vector<std::uint32_t> order(s.owned);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return s.id[a] < s.id[b]; });
  Digest d;
  d.add(world.step);
  for (std::uint32_t i : order) {
    d.add(s.id[i]);
    d.add(s.position[i]);
    d.add(s.velocity[i]);
    d.add(s.force[i]);
    d.add(s.radius[i]);
    if (s.rotates) {
      d.add(s.angularVelocity[i]);
      d.add(s.torque[i]);
    }
  }
  if (world.hasHistory && !world.needsRebuild) {
    const auto springs = contact::saveSprings(s, world.pairs, world.wallContacts, true);
    for (const auto& p : springs.pairs) {
      d.add(p.a);
      d.add(p.b);
      d.add(p.spring);
    }
    for (const auto& w : springs.walls) {
      d.add(w.particle);
      d.add(w.wall);
      d.add(w.spring);
    }
  }
  for (const Vec3& f : world.wallForces()) d.add(f);
  const int rank = world.context ? world.context->rank() : 0;
  if (FILE* out = std::fopen(path, "a")) {
    std::fprintf(out, "%s| rank %d step %lld particles %zu digest %016llx\n", commandLine().c_str(), rank,
                 static_cast<long long>(world.step), s.owned, static_cast<unsigned long long>(d.value));
    std::fclose(out);
  }
}

}  // namespace silodem::run
