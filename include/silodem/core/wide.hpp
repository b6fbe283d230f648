#pragma once
// Eight doubles at once (AVX-512), for evaluating eight pairs in one pass, and the scalar forms of its
// few mask operations, so that a contact law is written once for one contact and for eight. Every lane
// runs the same instructions, so a pair's result does not depend on its lane or on which pairs share
// its pass: there is no scalar remainder (the last pass masks its unused lanes).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "silodem/core/vec3.hpp"

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__) && defined(__AVX512BW__) && defined(__BMI2__)
#include <immintrin.h>
#define SILODEM_WIDE 1
#endif

namespace silodem {

// Scalar forms: a condition is a bool, select is the conditional, any/all are the condition itself.
inline bool anyOf(bool condition) { return condition; }
inline bool allOf(bool condition) { return condition; }
inline double select(bool condition, double yes, double no) { return condition ? yes : no; }
inline Vec3 select(bool condition, const Vec3& yes, const Vec3& no) { return condition ? yes : no; }

#if defined(SILODEM_WIDE)
struct WideMask {
  __mmask8 bits;
  WideMask operator|(WideMask o) const { return {static_cast<__mmask8>(bits | o.bits)}; }
  WideMask operator!() const { return {static_cast<__mmask8>(~bits)}; }
};
inline bool anyOf(WideMask m) { return m.bits != 0; }
inline bool allOf(WideMask m) { return m.bits == 0xff; }

struct Wide {
  __m512d v;
  Wide() = default;
  Wide(__m512d value) : v(value) {}
  Wide(double value) : v(_mm512_set1_pd(value)) {}  // the same value in every lane (also in mixed operations)
  Wide& operator-=(Wide o) { v = _mm512_sub_pd(v, o.v); return *this; }
};
inline Wide operator+(Wide a, Wide b) { return _mm512_add_pd(a.v, b.v); }
inline Wide operator-(Wide a, Wide b) { return _mm512_sub_pd(a.v, b.v); }
inline Wide operator*(Wide a, Wide b) { return _mm512_mul_pd(a.v, b.v); }
inline Wide operator/(Wide a, Wide b) { return _mm512_div_pd(a.v, b.v); }
inline Wide operator-(Wide a) { return _mm512_xor_pd(a.v, _mm512_set1_pd(-0.0)); }
inline WideMask operator<(Wide a, Wide b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ)}; }
inline WideMask operator>(Wide a, Wide b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ)}; }
inline WideMask operator!=(Wide a, Wide b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_NEQ_UQ)}; }
// The zero-masked forms with every lane on: the plain ones start from an undefined register, which GCC
// 12 reports as maybe uninitialized.
inline Wide sqrt(Wide a) { return _mm512_maskz_sqrt_pd(0xff, a.v); }
// std::max's semantics, (a < b) ? b : a, NaN included: vmaxpd returns its second operand unless the
// first is greater (and std::min's alike).
inline Wide max(Wide a, Wide b) { return _mm512_maskz_max_pd(0xff, b.v, a.v); }
inline Wide min(Wide a, Wide b) { return _mm512_maskz_min_pd(0xff, b.v, a.v); }
inline Wide select(WideMask m, Wide yes, Wide no) { return _mm512_mask_blend_pd(m.bits, no.v, yes.v); }

// Eight 3-vectors, one per lane, with the members of Vec3 the contact laws use.
struct WideVec3 {
  Wide x, y, z;
  static WideVec3 Zero() { return {0.0, 0.0, 0.0}; }
  static WideVec3 UnitZ() { return {0.0, 0.0, 1.0}; }
  Wide dot(const WideVec3& o) const { return x * o.x + y * o.y + z * o.z; }
  Wide squaredNorm() const { return dot(*this); }
  WideVec3 cross(const WideVec3& o) const { return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x}; }
  WideVec3& operator-=(const WideVec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
};
inline WideVec3 operator+(const WideVec3& a, const WideVec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline WideVec3 operator-(const WideVec3& a, const WideVec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline WideVec3 operator*(Wide s, const WideVec3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline WideVec3 operator*(const WideVec3& a, Wide s) { return {a.x * s, a.y * s, a.z * s}; }
inline WideVec3 operator/(const WideVec3& a, Wide s) { return {a.x / s, a.y / s, a.z / s}; }
inline WideVec3 select(WideMask m, const WideVec3& yes, const WideVec3& no) {
  return {select(m, yes.x, no.x), select(m, yes.y, no.y), select(m, yes.z, no.z)};
}

// The Vec3s of eight slots of a column (one per lane), as three registers: each slot's Vec3 one masked
// load, the eight turned into x, y and z (on this CPU 1.7 times faster than three gathers from L1, 2.6
// times from L2 and L3: bench_loads). Every lane reads its slot: a caller's unused lanes hold a valid
// one (0, from a masked load of the slots).
inline WideVec3 loadEach(const std::vector<Vec3>& field, __m256i slot) {
  alignas(32) std::uint32_t slots[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(slots), slot);
  const double* const base = field.data()->data();
  __m512d two[4];  // slots 2k and 2k + 1: x y z 0 x y z 0
  for (int k = 0; k < 4; ++k)
    two[k] = _mm512_insertf64x4(_mm512_zextpd256_pd512(_mm256_maskz_loadu_pd(0x7, base + 3 * std::size_t{slots[2 * k]})),
                                _mm256_maskz_loadu_pd(0x7, base + 3 * std::size_t{slots[2 * k + 1]}), 1);
  // x0 x2 z0 z2 x1 x3 z1 z3 (and 4-7), y0 y2 0 0 y1 y3 0 0 (and 4-7)
  const __m512d xz03 = _mm512_unpacklo_pd(two[0], two[1]), y03 = _mm512_unpackhi_pd(two[0], two[1]);
  const __m512d xz47 = _mm512_unpacklo_pd(two[2], two[3]), y47 = _mm512_unpackhi_pd(two[2], two[3]);
  const __m512i first = _mm512_setr_epi64(0, 4, 1, 5, 8, 12, 9, 13), third = _mm512_setr_epi64(2, 6, 3, 7, 10, 14, 11, 15);
  return {_mm512_permutex2var_pd(xz03, first, xz47), _mm512_permutex2var_pd(y03, first, y47),
          _mm512_permutex2var_pd(xz03, third, xz47)};
}
#endif

}  // namespace silodem
