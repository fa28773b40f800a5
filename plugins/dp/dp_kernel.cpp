// Variants of the DP's relaxation kernel (see dp_kernel.hpp). Compiled with -ffp-contract=off:
// every variant performs the same IEEE operations in the same order (no fused multiply-add), so
// their results are identical bit for bit and do not depend on the machine.
#include "dp_kernel.hpp"

#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 warns inside its own gather intrinsics (the _mm*_undefined_* source operand).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define HEVSIM_DP_X86 1
#include <immintrin.h>
#endif

namespace hevsim_dp {
namespace kernel {

namespace {
constexpr double kSnap = 1e-9;  // a successor this close to a node (in cells) takes the node's value
constexpr double kInfD = std::numeric_limits<double>::infinity();

inline double grid_top(const Relax& r) { return static_cast<double>(r.n - 1) + kSnap; }

// The cells a deferred state's index can fall in. A state with defer_lo <= s < defer_hi gets the
// index trunc(clamp(s + 1e-9, 0, n - 2)), which lies in [floor(defer_lo), floor(defer_hi) + 1]
// (clamped to the cells); one cell more on each side covers round-off. Why: a vector of eight
// consecutive indices outside this window has no deferred state, and the vector loops then skip
// the deferral test (the boundary's cell is one of thousands).
struct DeferWindow {
  std::int32_t lo, hi;
};
inline DeferWindow defer_window(const Relax& r) {
  const double last = static_cast<double>(r.n - 2);
  const double lo = r.defer_lo > 1.0 ? std::floor(std::min(r.defer_lo, last)) - 1.0 : 0.0;
  const double hi = r.defer_hi < last ? std::floor(std::max(r.defer_hi, 0.0)) + 2.0 : last;
  return {static_cast<std::int32_t>(lo), static_cast<std::int32_t>(std::min(hi, last))};
}

/// States from .. count - 1 one at a time: the definition the vector variants must reproduce.
std::size_t relax_tail(const Relax& r, std::size_t from, std::uint32_t* deferred, std::size_t nd) {
  const double top = grid_top(r), last_cell = static_cast<double>(r.n - 2);
  const double* __restrict xs = r.x;
  const double* __restrict jn = r.jn;
  double* __restrict jk = r.jk;
  double* __restrict best = r.best;
  if (r.fresh)
    for (std::size_t i = from; i < r.count; ++i) {
      jk[i] = kInfD;
      best[i] = r.none;
    }
  for (std::size_t i = from; i < r.count; ++i) {
    const double x = xs[i];
    const double s = (x - r.x0) * r.inv_dx;
    if (!(s >= -kSnap && s <= top && x >= r.x_min)) continue;
    if (s >= r.defer_lo && s < r.defer_hi) {
      deferred[nd++] = static_cast<std::uint32_t>(r.first + i);
      continue;
    }
    double sc = s + kSnap;
    sc = sc > 0.0 ? sc : 0.0;
    sc = sc < last_cell ? sc : last_cell;
    const std::int32_t id = static_cast<std::int32_t>(sc);
    const double w = s - static_cast<double>(id);
    const double a = jn[id], b = jn[id + 1];
    double j = w <= kSnap ? a : (w >= 1.0 - kSnap ? b : a + w * (b - a));
    j = j + r.cost;
    if (r.cost_i) j = j + r.cost_i[i];
    if (j < jk[i]) {
      jk[i] = j;
      best[i] = r.u;
    }
  }
  return nd;
}
}  // namespace

std::size_t relax_scalar(const Relax& r, std::uint32_t* deferred) { return relax_tail(r, 0, deferred, 0); }

// The two row scans are plain loops the compiler vectorises; the clones add AVX2 and AVX-512.
#if defined(HEVSIM_DP_X86) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define HEVSIM_DP_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define HEVSIM_DP_CLONES
#endif

HEVSIM_DP_CLONES std::size_t count_infinite(const double* p, std::size_t n) {
  std::size_t c = 0;
  for (std::size_t i = 0; i < n; ++i) c += p[i] == kInfD ? 1 : 0;
  return c;
}

HEVSIM_DP_CLONES std::size_t count_changes(const double* p, std::size_t n) {
  std::size_t c = 0;
  for (std::size_t i = 1; i < n; ++i) c += p[i] != p[i - 1] ? 1 : 0;
  return c;
}

#ifdef HEVSIM_DP_X86

// Why Defer is a template flag: most stages have no boundary inside a cell; without it the loop
// drops the deferral test and the mask walk (the kernels are instruction-bound).
template <bool Defer, bool Fresh>
__attribute__((target("avx2"))) std::size_t relax_avx2_t(const Relax& r, std::uint32_t* deferred) {
  const __m256d x0 = _mm256_set1_pd(r.x0), inv = _mm256_set1_pd(r.inv_dx), neg_snap = _mm256_set1_pd(-kSnap),
                top = _mm256_set1_pd(grid_top(r)), x_min = _mm256_set1_pd(r.x_min), dlo = _mm256_set1_pd(r.defer_lo),
                dhi = _mm256_set1_pd(r.defer_hi), snap = _mm256_set1_pd(kSnap), one_snap = _mm256_set1_pd(1.0 - kSnap),
                zero = _mm256_setzero_pd(), last_cell = _mm256_set1_pd(static_cast<double>(r.n - 2)),
                inf = _mm256_set1_pd(kInfD), cost = _mm256_set1_pd(r.cost), u = _mm256_set1_pd(r.u),
                none = _mm256_set1_pd(r.none);
  const __m128i lane = _mm_setr_epi32(0, 1, 2, 3);
  const DeferWindow win = defer_window(r);
  const double* __restrict xs = r.x;
  const double* __restrict jn = r.jn;
  double* __restrict jk = r.jk;
  double* __restrict best = r.best;
  std::size_t nd = 0, i = 0;
  for (; i + 4 <= r.count; i += 4) {
    const __m256d x = _mm256_loadu_pd(xs + i);
    const __m256d s = _mm256_mul_pd(_mm256_sub_pd(x, x0), inv);
    __m256d ok = _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(s, neg_snap, _CMP_GE_OQ), _mm256_cmp_pd(s, top, _CMP_LE_OQ)),
                               _mm256_cmp_pd(x, x_min, _CMP_GE_OQ));
    // max_pd returns its second operand for NaN, so NaN lanes index node 0 (and are not ok).
    const __m256d sc = _mm256_min_pd(_mm256_max_pd(_mm256_add_pd(s, snap), zero), last_cell);
    const __m128i id = _mm256_cvttpd_epi32(sc);
    const __m256d w = _mm256_sub_pd(s, _mm256_cvtepi32_pd(id));
    const int id0 = _mm_cvtsi128_si32(id);
    __m256d a, b;
    bool test = Defer;
    if (__builtin_expect(_mm_movemask_epi8(_mm_cmpeq_epi32(id, _mm_add_epi32(_mm_set1_epi32(id0), lane))) == 0xFFFF,
                         1)) {
      a = _mm256_loadu_pd(jn + id0);  // consecutive cells: id0 + 3 <= n - 2
      b = _mm256_loadu_pd(jn + id0 + 1);
      test = Defer && id0 + 3 >= win.lo && id0 <= win.hi;
    } else {
      a = _mm256_i32gather_pd(jn, id, 8);
      b = _mm256_i32gather_pd(jn + 1, id, 8);
    }
    __m256d dfr = _mm256_setzero_pd();
    if (test) {
      dfr = _mm256_and_pd(ok, _mm256_and_pd(_mm256_cmp_pd(s, dlo, _CMP_GE_OQ), _mm256_cmp_pd(s, dhi, _CMP_LT_OQ)));
      ok = _mm256_andnot_pd(dfr, ok);
    }
    __m256d j = _mm256_add_pd(a, _mm256_mul_pd(w, _mm256_sub_pd(b, a)));
    j = _mm256_blendv_pd(j, b, _mm256_cmp_pd(w, one_snap, _CMP_GE_OQ));
    j = _mm256_blendv_pd(j, a, _mm256_cmp_pd(w, snap, _CMP_LE_OQ));
    j = _mm256_add_pd(j, cost);
    j = _mm256_blendv_pd(inf, j, ok);
    const __m256d old = Fresh ? inf : _mm256_loadu_pd(jk + i);
    const __m256d better = _mm256_cmp_pd(j, old, _CMP_LT_OQ);
    _mm256_storeu_pd(jk + i, _mm256_blendv_pd(old, j, better));
    _mm256_storeu_pd(best + i, _mm256_blendv_pd(Fresh ? none : _mm256_loadu_pd(best + i), u, better));
    if (test)
      for (unsigned m = static_cast<unsigned>(_mm256_movemask_pd(dfr)); m; m &= m - 1)
        deferred[nd++] = static_cast<std::uint32_t>(r.first + i + static_cast<std::size_t>(__builtin_ctz(m)));
  }
  return relax_tail(r, i, deferred, nd);
}

template <bool Defer, bool Fresh>
__attribute__((target("avx512f,avx2"))) std::size_t relax_avx512_t(const Relax& r, std::uint32_t* deferred) {
  const __m512d x0 = _mm512_set1_pd(r.x0), inv = _mm512_set1_pd(r.inv_dx), neg_snap = _mm512_set1_pd(-kSnap),
                top = _mm512_set1_pd(grid_top(r)), x_min = _mm512_set1_pd(r.x_min), dlo = _mm512_set1_pd(r.defer_lo),
                dhi = _mm512_set1_pd(r.defer_hi), snap = _mm512_set1_pd(kSnap), one_snap = _mm512_set1_pd(1.0 - kSnap),
                zero = _mm512_setzero_pd(), last_cell = _mm512_set1_pd(static_cast<double>(r.n - 2)),
                cost = _mm512_set1_pd(r.cost), u = _mm512_set1_pd(r.u), inf = _mm512_set1_pd(kInfD),
                none = _mm512_set1_pd(r.none);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const DeferWindow win = defer_window(r);
  const double* __restrict xs = r.x;
  const double* __restrict jn = r.jn;
  double* __restrict jk = r.jk;
  double* __restrict best = r.best;
  std::size_t nd = 0, i = 0;
  for (; i + 8 <= r.count; i += 8) {
    const __m512d x = _mm512_loadu_pd(xs + i);
    const __m512d s = _mm512_mul_pd(_mm512_sub_pd(x, x0), inv);
    __mmask8 ok =
        static_cast<__mmask8>(_mm512_cmp_pd_mask(s, neg_snap, _CMP_GE_OQ) & _mm512_cmp_pd_mask(s, top, _CMP_LE_OQ) &
                              _mm512_cmp_pd_mask(x, x_min, _CMP_GE_OQ));
    const __m512d sc = _mm512_min_pd(_mm512_max_pd(_mm512_add_pd(s, snap), zero), last_cell);
    const __m256i id = _mm512_cvttpd_epi32(sc);
    const __m512d w = _mm512_sub_pd(s, _mm512_cvtepi32_pd(id));
    const int id0 = _mm_cvtsi128_si32(_mm256_castsi256_si128(id));
    __m512d a, b;
    bool test = Defer;
    if (__builtin_expect(
            _mm256_movemask_epi8(_mm256_cmpeq_epi32(id, _mm256_add_epi32(_mm256_set1_epi32(id0), lane))) == -1, 1)) {
      a = _mm512_loadu_pd(jn + id0);  // consecutive cells: id0 + 7 <= n - 2
      b = _mm512_loadu_pd(jn + id0 + 1);
      test = Defer && id0 + 7 >= win.lo && id0 <= win.hi;
    } else {
      a = _mm512_i32gather_pd(id, jn, 8);
      b = _mm512_i32gather_pd(id, jn + 1, 8);
    }
    __mmask8 dfr = 0;
    if (test) {
      dfr = static_cast<__mmask8>(ok & _mm512_cmp_pd_mask(s, dlo, _CMP_GE_OQ) & _mm512_cmp_pd_mask(s, dhi, _CMP_LT_OQ));
      ok = static_cast<__mmask8>(ok & ~dfr);
    }
    __m512d j = _mm512_add_pd(a, _mm512_mul_pd(w, _mm512_sub_pd(b, a)));
    j = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(w, one_snap, _CMP_GE_OQ), j, b);
    j = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(w, snap, _CMP_LE_OQ), j, a);
    j = _mm512_add_pd(j, cost);
    // Blend and a full store: measured at least as fast here as a masked store.
    const __m512d old = Fresh ? inf : _mm512_loadu_pd(jk + i);
    const __mmask8 better = _mm512_mask_cmp_pd_mask(ok, j, old, _CMP_LT_OQ);
    _mm512_storeu_pd(jk + i, _mm512_mask_blend_pd(better, old, j));
    _mm512_storeu_pd(best + i, _mm512_mask_blend_pd(better, Fresh ? none : _mm512_loadu_pd(best + i), u));
    if (test)
      for (unsigned m = dfr; m; m &= m - 1)
        deferred[nd++] = static_cast<std::uint32_t>(r.first + i + static_cast<std::size_t>(__builtin_ctz(m)));
  }
  return relax_tail(r, i, deferred, nd);
}

inline bool defers(const Relax& r) { return r.defer_lo < r.defer_hi; }

std::size_t relax_avx2(const Relax& r, std::uint32_t* deferred) {
  if (r.fresh) return defers(r) ? relax_avx2_t<true, true>(r, deferred) : relax_avx2_t<false, true>(r, deferred);
  return defers(r) ? relax_avx2_t<true, false>(r, deferred) : relax_avx2_t<false, false>(r, deferred);
}
std::size_t relax_avx512(const Relax& r, std::uint32_t* deferred) {
  if (r.fresh) return defers(r) ? relax_avx512_t<true, true>(r, deferred) : relax_avx512_t<false, true>(r, deferred);
  return defers(r) ? relax_avx512_t<true, false>(r, deferred) : relax_avx512_t<false, false>(r, deferred);
}

bool cpu_has(const char* variant) {
  if (std::strcmp(variant, "scalar") == 0) return true;
  __builtin_cpu_init();
  if (std::strcmp(variant, "avx2") == 0) return __builtin_cpu_supports("avx2");
  if (std::strcmp(variant, "avx512") == 0) return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2");
  return false;
}

#else

std::size_t relax_avx2(const Relax& r, std::uint32_t* deferred) { return relax_scalar(r, deferred); }
std::size_t relax_avx512(const Relax& r, std::uint32_t* deferred) { return relax_scalar(r, deferred); }
bool cpu_has(const char* variant) { return std::strcmp(variant, "scalar") == 0; }

#endif

RelaxFn relax_best(const char** name) {
  const char* n = "scalar";
  RelaxFn f = relax_scalar;
  // HEVSIM_DP_KERNEL=scalar|avx2 picks a slower variant (benchmarks, comparisons); a variant this
  // CPU lacks, or any other value, is ignored.
  const char* want = std::getenv("HEVSIM_DP_KERNEL");
  if (want && std::strcmp(want, "scalar") == 0) {
    f = relax_scalar;
  } else if (want && std::strcmp(want, "avx2") == 0 && cpu_has("avx2")) {
    n = "avx2";
    f = relax_avx2;
  } else if (cpu_has("avx512")) {
    n = "avx512";
    f = relax_avx512;
  } else if (cpu_has("avx2")) {
    n = "avx2";
    f = relax_avx2;
  }
  if (name) *name = n;
  return f;
}

}  // namespace kernel
}  // namespace hevsim_dp
