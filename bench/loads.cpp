// bench_loads: eight particles' Vec3s read into three registers at random slots of a column, as the
// pair pass reads centres, velocities, spins and springs: three gathers (one per component) against
// eight masked loads and a transpose (loadEach). Counter per_8_vec3: the time of one such read.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

#include "silodem/core/wide.hpp"

namespace silodem::bench {
namespace {

#if defined(SILODEM_WIDE)
constexpr std::size_t kReads = 4096;  // eight slots each

struct Column {
  std::vector<Vec3> values;
  std::vector<std::uint32_t> slots;
  explicit Column(std::size_t particles) : values(particles), slots(8 * kReads) {
    for (std::size_t k = 0; k < particles; ++k) values[k] = Vec3(k, 2.0 * k, 3.0 * k);
    std::mt19937 random(1);
    for (auto& slot : slots) slot = static_cast<std::uint32_t>(random() % particles);
  }
};

template <class Read>
void run(benchmark::State& state, Read read) {
  const Column column(static_cast<std::size_t>(state.range(0)));
  __m512d sum = _mm512_setzero_pd();
  for (auto _ : state) {
    for (std::size_t k = 0; k < kReads; ++k) {
      const WideVec3 v = read(column, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&column.slots[8 * k])));
      sum = _mm512_add_pd(sum, _mm512_add_pd(v.x.v, _mm512_add_pd(v.y.v, v.z.v)));
    }
  }
  benchmark::DoNotOptimize(sum);
  // seconds per eight Vec3s, printed with an SI prefix (5.3n: 5.3 ns)
  state.counters["per_8_vec3"] = benchmark::Counter(static_cast<double>(state.iterations() * kReads),
                                                    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["column_KiB"] = static_cast<double>(column.values.size() * sizeof(Vec3)) / 1024.0;
}

void threeGathers(benchmark::State& state) {
  run(state, [](const Column& c, __m256i slot) {
    const __m256i slot3 = _mm256_mullo_epi32(slot, _mm256_set1_epi32(3));
    const double* base = c.values.data()->data();
    return WideVec3{_mm512_i32gather_pd(slot3, base, 8), _mm512_i32gather_pd(slot3, base + 1, 8),
                    _mm512_i32gather_pd(slot3, base + 2, 8)};
  });
}
void loadsAndTranspose(benchmark::State& state) {
  run(state, [](const Column& c, __m256i slot) { return loadEach(c.values, slot); });
}

// 1,000 particles (24 KiB: L1), 20,000 (469 KiB: L2, box-settle), 400,000 (9.2 MiB: L3).
BENCHMARK(threeGathers)->Arg(1000)->Arg(20000)->Arg(400000);
BENCHMARK(loadsAndTranspose)->Arg(1000)->Arg(20000)->Arg(400000);
#endif

}  // namespace
}  // namespace silodem::bench

BENCHMARK_MAIN();
