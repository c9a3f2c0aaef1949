// The trace's set-up and walks eight rays per instruction (AVX-512 F, CD, DQ, VL), chosen at run
// time (detail::avx512Available()); every lane takes the scalar code's decisions and gives its bits.
#include <cstdlib>
#include <string>

#include "vantage/metrics/detail/ray_walk.h"
#include "vantage/metrics/detail/trace_internal.h"

#ifdef VANTAGE_HAVE_AVX512
#include <immintrin.h>
#endif

namespace vantage::metrics::detail {

#ifdef VANTAGE_HAVE_AVX512
#define VANTAGE_AVX512 VANTAGE_AVX512_TARGET

// The CPU has what the vectorised code needs, and VANTAGE_DISABLE_AVX512 is unset or "0" (set it
// to run the scalar code, e.g. to compare).
bool cpuHasAvx512() {
  static const bool has = [] {
    const char* off = std::getenv("VANTAGE_DISABLE_AVX512");
    if (off != nullptr && off[0] != '\0' && std::string(off) != "0") return false;
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
           __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
  }();
  return has;
}

// GCC 12's AVX-512 intrinsics start some results from an undefined register, which
// -Wmaybe-uninitialized reports as a use (a known false positive).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
// setupRowScalar() eight rays at a time, operation for operation (IEEE arithmetic gives the same
// bits; trace.cpp is built without floating-point contraction), with the rays that enter the
// grid compressed to the front of each register.
VANTAGE_AVX512 int setupRowAvx512(const SetupView& v, const float* dir, int count, detail::RayStarts& out) {
  const __m512i pick_x = _mm512_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m512i pick_y = _mm512_setr_epi32(1, 4, 7, 10, 13, 16, 19, 22, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m512i pick_z = _mm512_setr_epi32(2, 5, 8, 11, 14, 17, 20, 23, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d never = _mm512_set1_pd(kNever), cap = _mm512_set1_pd(kFixedCap);
  const __m512d scale = _mm512_set1_pd(kFixedScale), half = _mm512_set1_pd(0.5);
  const __m512d inv_scale = _mm512_set1_pd(1.0 / kFixedScale), inv_res = _mm512_set1_pd(v.inv_res);
  __m512d r[9];
  for (int k = 0; k < 9; ++k) r[k] = _mm512_set1_pd(v.rot(k / 3, k % 3));
  int walks = 0;
  for (int i = 0; i < count; i += 8) {
    const int lanes = count - i < 8 ? count - i : 8;
    const __mmask8 valid = static_cast<__mmask8>((1u << lanes) - 1);
    const int floats = 3 * lanes;
    const __mmask16 m_lo = static_cast<__mmask16>(floats >= 16 ? 0xFFFFu : (1u << floats) - 1);
    const __mmask16 m_hi = static_cast<__mmask16>(floats > 16 ? (1u << (floats - 16)) - 1 : 0u);
    const __m512 lo = _mm512_maskz_loadu_ps(m_lo, dir + 3 * i);
    const __m512 hi = _mm512_maskz_loadu_ps(m_hi, dir + 3 * i + 16);
    const __m512d x = _mm512_cvtps_pd(_mm512_castps512_ps256(_mm512_permutex2var_ps(lo, pick_x, hi)));
    const __m512d y = _mm512_cvtps_pd(_mm512_castps512_ps256(_mm512_permutex2var_ps(lo, pick_y, hi)));
    const __m512d z = _mm512_cvtps_pd(_mm512_castps512_ps256(_mm512_permutex2var_ps(lo, pick_z, hi)));
    __m512d d[3], inv[3];
    __mmask8 pos[3], neg[3];
    for (int a = 0; a < 3; ++a) {
      const __m512d dw =
          _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(r[3 * a], x), _mm512_mul_pd(r[3 * a + 1], y)),
                        _mm512_mul_pd(r[3 * a + 2], z));
      d[a] = _mm512_mul_pd(dw, inv_res);
    }
    __m512d t0 = zero, t1 = _mm512_set1_pd(v.max_range);
    __mmask8 hit = valid;
    for (int a = 0; a < 3; ++a) {
      pos[a] = _mm512_cmp_pd_mask(d[a], zero, _CMP_GT_OQ);
      neg[a] = _mm512_cmp_pd_mask(d[a], zero, _CMP_LT_OQ);
      const __mmask8 moves = pos[a] | neg[a];
      if (v.p[a] < 0.0 || v.p[a] >= v.n[a]) hit &= moves;  // a ray parallel to the slab, outside it
      inv[a] = _mm512_maskz_div_pd(moves, one, d[a]);
      const __m512d ta = _mm512_mul_pd(_mm512_set1_pd(-v.p[a]), inv[a]);
      const __m512d tb = _mm512_mul_pd(_mm512_set1_pd(v.n[a] - v.p[a]), inv[a]);
      const __mmask8 swap = _mm512_cmp_pd_mask(ta, tb, _CMP_GT_OQ);
      const __m512d near = _mm512_mask_blend_pd(swap, ta, tb), far = _mm512_mask_blend_pd(swap, tb, ta);
      t0 = _mm512_mask_mov_pd(t0, moves & _mm512_cmp_pd_mask(t0, near, _CMP_LT_OQ), near);
      t1 = _mm512_mask_mov_pd(t1, moves & _mm512_cmp_pd_mask(far, t1, _CMP_LT_OQ), far);
    }
    hit &= _mm512_cmp_pd_mask(t0, t1, _CMP_LT_OQ);
    if (hit == 0) continue;
    __m512i cell = _mm512_setzero_si512(), packed = _mm512_setzero_si512(), octant = _mm512_setzero_si512();
    const std::size_t w = static_cast<std::size_t>(walks);
    for (int a = 0; a < 3; ++a) {
      const __m512d pa = _mm512_set1_pd(v.p[a]);
      __m512d entry = _mm512_add_pd(pa, _mm512_mul_pd(t0, d[a]));
      // Clamping to [-1, n] first keeps the conversion in range and changes no clamped result.
      entry = _mm512_min_pd(_mm512_max_pd(entry, _mm512_set1_pd(-1.0)), _mm512_set1_pd(v.n[a]));
      __m512i ca =
          _mm512_cvttpd_epi64(_mm512_roundscale_pd(entry, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
      ca = _mm512_min_epi64(_mm512_max_epi64(ca, _mm512_setzero_si512()), _mm512_set1_epi64(v.n[a] - 1));
      const __m512d cd = _mm512_cvtepi64_pd(ca);
      cell = _mm512_add_epi64(cell, _mm512_mullo_epi64(ca, _mm512_set1_epi64(v.stride[a])));
      __m512d t_max = never, t_delta = never;
      t_max = _mm512_mask_mul_pd(t_max, pos[a], _mm512_sub_pd(_mm512_add_pd(cd, one), pa), inv[a]);
      t_max = _mm512_mask_mul_pd(t_max, neg[a], _mm512_sub_pd(cd, pa), inv[a]);
      t_delta = _mm512_mask_mov_pd(t_delta, pos[a], inv[a]);
      t_delta = _mm512_mask_sub_pd(t_delta, neg[a], zero, inv[a]);  // -inv: a sign flip, exact
      const __m512i tf =
          _mm512_cvttpd_epi64(_mm512_add_pd(_mm512_mul_pd(_mm512_min_pd(t_max, cap), scale), half));
      const __m512i dtf =
          _mm512_cvttpd_epi64(_mm512_add_pd(_mm512_mul_pd(_mm512_min_pd(t_delta, cap), scale), half));
      const __m512i stride = _mm512_set1_epi64(v.stride[a]);
      __m512i dcell = _mm512_maskz_mov_epi64(pos[a], stride);
      dcell = _mm512_mask_sub_epi64(dcell, neg[a], _mm512_setzero_si512(), stride);
      __m512i left = _mm512_maskz_sub_epi64(pos[a], _mm512_set1_epi64(v.n[a] - 1), ca);
      left = _mm512_mask_mov_epi64(left, neg[a], ca);
      packed = _mm512_or_si512(
          packed, _mm512_slli_epi64(_mm512_sub_epi64(_mm512_set1_epi64(kFieldFull), left), kFieldBits * a));
      octant = _mm512_mask_or_epi64(octant, neg[a], octant, _mm512_set1_epi64(std::int64_t{1} << a));
      const __m512d inv_dt = _mm512_mul_pd(_mm512_abs_pd(d[a]), inv_scale);
      _mm512_storeu_si512(out.t[a].data() + w, _mm512_maskz_compress_epi64(hit, tf));
      _mm512_storeu_si512(out.dt[a].data() + w, _mm512_maskz_compress_epi64(hit, dtf));
      _mm512_storeu_si512(out.dcell[a].data() + w, _mm512_maskz_compress_epi64(hit, dcell));
      _mm512_storeu_pd(out.inv_dt[a].data() + w, _mm512_maskz_compress_pd(hit, inv_dt));
    }
    _mm512_storeu_si512(out.cell.data() + w, _mm512_maskz_compress_epi64(hit, cell));
    _mm512_storeu_si512(out.packed.data() + w, _mm512_maskz_compress_epi64(hit, packed));
    _mm512_storeu_si512(out.octant.data() + w, _mm512_maskz_compress_epi64(hit, octant));
    walks += __builtin_popcount(static_cast<unsigned>(hit));
  }
  return walks;
}

// crossingsBefore() per lane.
VANTAGE_AVX512 inline __m512i crossingsBefore8(__m512i t, __m512i dt, __m512d inv_dt, __m512i limit) {
  const __m512i zero = _mm512_setzero_si512(), one = _mm512_set1_epi64(1);
  const __m512i diff = _mm512_sub_epi64(limit, t);
  const __mmask8 pos = _mm512_cmpgt_epi64_mask(diff, zero);
  __m512i m = _mm512_cvttpd_epi64(_mm512_mul_pd(_mm512_cvtepi64_pd(diff), inv_dt));
  m = _mm512_maskz_add_epi64(pos, m, one);
  const __m512i before =
      _mm512_add_epi64(t, _mm512_mullo_epi64(_mm512_sub_epi64(m, one), dt));  // t + (m - 1) dt
  const __mmask8 dec = _mm512_cmpgt_epi64_mask(m, zero) & _mm512_cmpge_epi64_mask(before, limit);
  const __mmask8 up =
      static_cast<__mmask8>(~dec) & _mm512_cmplt_epi64_mask(_mm512_add_epi64(before, dt), limit);
  m = _mm512_mask_sub_epi64(m, dec, m, one);
  return _mm512_mask_add_epi64(m, up, m, one);
}

// The class of cell c[l] in each lane of `mask` (0 elsewhere): 32-bit gathers at the cells' own
// bytes, except for the last three cells of the grid, whose 4 bytes would run past the array
// (those lanes are read one by one).
VANTAGE_AVX512 inline __m512i classOf8(const UniqueWalk& u, __mmask8 mask, __m512i c) {
  const __mmask8 safe = mask & _mm512_cmplt_epi64_mask(c, _mm512_set1_epi64(u.cells - 3));
  const __m256i words = _mm512_mask_i64gather_epi32(_mm256_setzero_si256(), safe, c, u.cls, 1);
  __m512i k = _mm512_and_si512(_mm512_cvtepu32_epi64(words), _mm512_set1_epi64(0xFF));
  if (const unsigned rest = mask & static_cast<__mmask8>(~safe)) {
    alignas(64) std::int64_t cells[8], kinds[8];
    _mm512_store_si512(cells, c);
    _mm512_store_si512(kinds, k);
    for (unsigned m = rest; m != 0; m &= m - 1) {
      const int l = __builtin_ctz(m);
      kinds[l] = static_cast<std::int64_t>(u.cls[cells[l]]);
    }
    k = _mm512_load_si512(kinds);
  }
  return k;
}

// Eight rays of the vectorised unique-cell walk, one per lane.
struct Lanes {
  __m512i tx, ty, tz, dtx, dty, dtz, dcx, dcy, dcz, cell, packed, packed_start, cube_base;
  __m512d ix, iy, iz;
  __mmask8 valid = 0, act = 0, left = 0;
  int lanes = 0;
  std::int64_t* events = nullptr;  // lane l's notes at events[l * capacity]
  int base = 0;                    // lane l walks ray base + l of the row
  __m512i count;                   // notes per lane
  __m512i lane_offset;             // l * capacity
  __m512d sig, oa, uv, vis;        // the all-fields walk's per-ray sums and visibility
};

// Loads rays [base, base + lanes) of `st` into `g`.
VANTAGE_AVX512 inline void loadLanes(Lanes& g, const detail::RayStarts& st, int base, int lanes,
                                     std::int64_t cells) {
  const __mmask8 valid = static_cast<__mmask8>((1u << lanes) - 1);
  g.tx = _mm512_maskz_loadu_epi64(valid, st.t[0].data() + base);
  g.ty = _mm512_maskz_loadu_epi64(valid, st.t[1].data() + base);
  g.tz = _mm512_maskz_loadu_epi64(valid, st.t[2].data() + base);
  g.dtx = _mm512_maskz_loadu_epi64(valid, st.dt[0].data() + base);
  g.dty = _mm512_maskz_loadu_epi64(valid, st.dt[1].data() + base);
  g.dtz = _mm512_maskz_loadu_epi64(valid, st.dt[2].data() + base);
  g.ix = _mm512_maskz_loadu_pd(valid, st.inv_dt[0].data() + base);
  g.iy = _mm512_maskz_loadu_pd(valid, st.inv_dt[1].data() + base);
  g.iz = _mm512_maskz_loadu_pd(valid, st.inv_dt[2].data() + base);
  g.dcx = _mm512_maskz_loadu_epi64(valid, st.dcell[0].data() + base);
  g.dcy = _mm512_maskz_loadu_epi64(valid, st.dcell[1].data() + base);
  g.dcz = _mm512_maskz_loadu_epi64(valid, st.dcell[2].data() + base);
  g.cell = _mm512_maskz_loadu_epi64(valid, st.cell.data() + base);
  g.packed = _mm512_maskz_loadu_epi64(valid, st.packed.data() + base);
  g.packed_start = g.packed;
  g.cube_base =
      _mm512_mullo_epi64(_mm512_maskz_loadu_epi64(valid, st.octant.data() + base), _mm512_set1_epi64(cells));
  g.valid = g.act = valid;
  g.left = 0;
  g.lanes = lanes;
  g.base = base;
  g.count = _mm512_setzero_si512();
  g.sig = g.oa = g.uv = _mm512_setzero_pd();
  g.vis = _mm512_set1_pd(1.0);
}

// One visit of every active lane of `g`: exactly the scalar walk's loop body (kAll:
// traceFast<true, false>, every cell with the per-ray sums; else traceFast<false, true>, free
// space skipped), under masks instead of branches.
template <bool kAll, bool kTouched>
VANTAGE_AVX512 __attribute__((always_inline)) inline void visitLanes(Lanes& g, UniqueWalk& u) {
  const __m512i zero = _mm512_setzero_si512(), one = _mm512_set1_epi64(1);
  const __m512i range = _mm512_set1_epi64(u.range_fixed);
  const __m512i field_full = _mm512_set1_epi64(kFieldFull), field_mask = _mm512_set1_epi64(kFieldMask);
  __mmask8 act = g.act;
  // walkRay's axis rule: y before x, z before both.
  const __mmask8 x_lt_y = _mm512_cmplt_epi64_mask(g.tx, g.ty);
  const __m512i txy = _mm512_mask_blend_epi64(x_lt_y, g.ty, g.tx);
  const __mmask8 sz = _mm512_cmpge_epi64_mask(txy, g.tz);
  const __mmask8 sx = x_lt_y & static_cast<__mmask8>(~sz), sy = static_cast<__mmask8>(~x_lt_y & ~sz);
  const __m512i t_cur = _mm512_mask_blend_epi64(sz, txy, g.tz);
  // The cube side of this cell: the aligned 32-bit word holding its byte (never past the array's
  // end: 8 * cells is a multiple of 4), then the byte.
  __m512i side = zero, kind = zero;
  if constexpr (kAll) {
    kind = classOf8(u, act, g.cell);
  } else {
    const __m512i idx = _mm512_add_epi64(g.cube_base, g.cell);
    const __m256i words =
        _mm512_mask_i64gather_epi32(_mm256_setzero_si256(), act, _mm512_srli_epi64(idx, 2), u.cubes, 4);
    side =
        _mm512_and_si512(_mm512_srlv_epi64(_mm512_cvtepu32_epi64(words),
                                           _mm512_slli_epi64(_mm512_and_si512(idx, _mm512_set1_epi64(3)), 3)),
                         _mm512_set1_epi64(0xFF));
  }
  const __m512i inc = _mm512_mask_blend_epi64(
      sz, _mm512_mask_blend_epi64(sy, one, _mm512_set1_epi64(std::int64_t{1} << kFieldBits)),
      _mm512_set1_epi64(std::int64_t{1} << (2 * kFieldBits)));
  const __m512i dc = _mm512_mask_blend_epi64(sz, _mm512_mask_blend_epi64(sy, g.dcx, g.dcy), g.dcz);
  const __mmask8 nonfree =
      kAll ? act & _mm512_cmpneq_epi64_mask(kind, zero) : act & _mm512_cmpeq_epi64_mask(side, zero);
  if constexpr (kAll) {
    // Every cell counts in the ray's sums; visibility is the product of (1 - p) before the cell.
    const __m512d h = _mm512_cvtps_pd(_mm512_mask_i64gather_ps(_mm256_setzero_ps(), act, g.cell, u.ent, 4));
    const __mmask8 unk = act & _mm512_cmpeq_epi64_mask(kind, one);
    g.sig = _mm512_mask_add_pd(g.sig, act, g.sig, h);
    g.oa = _mm512_mask_add_pd(g.oa, unk, g.oa, _mm512_mul_pd(g.vis, h));
    g.uv = _mm512_mask_add_pd(g.uv, unk, g.uv, g.vis);
    // Unique free cells (touched): a free cell counts when its mark is old and no earlier lane
    // has the same cell (lanes outside the mask get distinct negative stand-ins).
    const __mmask8 free = act & static_cast<__mmask8>(~nonfree);
    if (kTouched && free) {
      const __m512i gen = _mm512_set1_epi64(u.free_gen);
      const __m256i marks =
          _mm512_mask_i64gather_epi32(_mm256_setzero_si256(), free, g.cell, u.free_marks, 4);
      const __mmask8 fresh = free & _mm512_cmpneq_epi64_mask(_mm512_cvtepu32_epi64(marks), gen);
      const __m512i ids = _mm512_mask_blend_epi64(
          fresh, _mm512_sub_epi64(_mm512_set1_epi64(-1), _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7)), g.cell);
      const __mmask8 first =
          fresh & _mm512_testn_epi64_mask(_mm512_conflict_epi64(ids), _mm512_conflict_epi64(ids));
      u.touched_free += __builtin_popcount(static_cast<unsigned>(first));
      _mm512_mask_i64scatter_epi32(u.free_marks, free, g.cell, _mm512_cvtepi64_epi32(gen), 4);
    }
  }
  if (nonfree) {
    // Unknown cells are noted; the first occupied cell ends the ray (RSV when the next cell along
    // it lies inside the grid and is unknown). The notes go to each lane's list at its count.
    if constexpr (!kAll) kind = classOf8(u, nonfree, g.cell);
    const __mmask8 occ = nonfree & _mm512_cmpeq_epi64_mask(kind, _mm512_set1_epi64(2));
    __m512i note = _mm512_add_epi64(_mm512_slli_epi64(g.cell, 2),
                                    _mm512_mask_blend_epi64(occ, one, _mm512_set1_epi64(2)));
    if (occ) {
      const __mmask8 ahead =
          occ & _mm512_testn_epi64_mask(_mm512_add_epi64(g.packed, inc), _mm512_set1_epi64(kGuards));
      const __m512i next = classOf8(u, ahead, _mm512_add_epi64(g.cell, dc));
      const __mmask8 rear = ahead & _mm512_cmpeq_epi64_mask(next, one);
      note = _mm512_mask_add_epi64(note, rear, note, one);
      act &= static_cast<__mmask8>(~occ);
    }
    _mm512_mask_i64scatter_epi64(g.events, nonfree, _mm512_add_epi64(g.lane_offset, g.count), note, 8);
    g.count = _mm512_mask_add_epi64(g.count, nonfree, g.count, one);
  }
  if constexpr (kAll) {
    const __m512d p = _mm512_cvtps_pd(_mm512_mask_i64gather_ps(_mm256_setzero_ps(), act, g.cell, u.prob, 4));
    g.vis = _mm512_mask_mul_pd(g.vis, act, g.vis, _mm512_sub_pd(_mm512_set1_pd(1.0), p));
  }
  act &= static_cast<__mmask8>(~_mm512_cmpge_epi64_mask(t_cur, range));
  // Skip through the free cube ahead where it lets the ray move kMinSkipCells or more.
  const __m512i r = _mm512_sub_epi64(side, one);
  __mmask8 skip = kAll ? 0 : act & _mm512_cmpge_epi64_mask(r, _mm512_set1_epi64(kMinSkipCells));
  if (skip) {
    const __m512i rx =
        _mm512_min_epi64(r, _mm512_sub_epi64(field_full, _mm512_and_si512(g.packed, field_mask)));
    const __m512i ry = _mm512_min_epi64(
        r,
        _mm512_sub_epi64(field_full, _mm512_and_si512(_mm512_srli_epi64(g.packed, kFieldBits), field_mask)));
    const __m512i rz = _mm512_min_epi64(
        r, _mm512_sub_epi64(field_full,
                            _mm512_and_si512(_mm512_srli_epi64(g.packed, 2 * kFieldBits), field_mask)));
    __m512i limit = range;
    const __mmask8 bx = _mm512_cmplt_epi64_mask(g.dtx, range) | _mm512_cmpeq_epi64_mask(rx, zero);
    const __mmask8 by = _mm512_cmplt_epi64_mask(g.dty, range) | _mm512_cmpeq_epi64_mask(ry, zero);
    const __mmask8 bz = _mm512_cmplt_epi64_mask(g.dtz, range) | _mm512_cmpeq_epi64_mask(rz, zero);
    limit = _mm512_mask_min_epi64(limit, bx, limit, _mm512_add_epi64(g.tx, _mm512_mullo_epi64(rx, g.dtx)));
    limit = _mm512_mask_min_epi64(limit, by, limit, _mm512_add_epi64(g.ty, _mm512_mullo_epi64(ry, g.dty)));
    limit = _mm512_mask_min_epi64(limit, bz, limit, _mm512_add_epi64(g.tz, _mm512_mullo_epi64(rz, g.dtz)));
    skip &= _mm512_cmpgt_epi64_mask(limit, t_cur);  // else the next crossing leaves the grid: step
    const __m512i mx = crossingsBefore8(g.tx, g.dtx, g.ix, limit);
    const __m512i my = crossingsBefore8(g.ty, g.dty, g.iy, limit);
    const __m512i mz = crossingsBefore8(g.tz, g.dtz, g.iz, limit);
    g.tx = _mm512_mask_add_epi64(g.tx, skip, g.tx, _mm512_mullo_epi64(mx, g.dtx));
    g.ty = _mm512_mask_add_epi64(g.ty, skip, g.ty, _mm512_mullo_epi64(my, g.dty));
    g.tz = _mm512_mask_add_epi64(g.tz, skip, g.tz, _mm512_mullo_epi64(mz, g.dtz));
    const __m512i moved =
        _mm512_add_epi64(_mm512_add_epi64(_mm512_mullo_epi64(mx, g.dcx), _mm512_mullo_epi64(my, g.dcy)),
                         _mm512_mullo_epi64(mz, g.dcz));
    g.cell = _mm512_mask_add_epi64(g.cell, skip, g.cell, moved);
    const __m512i fields = _mm512_add_epi64(_mm512_add_epi64(mx, _mm512_slli_epi64(my, kFieldBits)),
                                            _mm512_slli_epi64(mz, 2 * kFieldBits));
    g.packed = _mm512_mask_add_epi64(g.packed, skip, g.packed, fields);
  }
  // One step along the chosen axis; a walk whose step would leave the grid ends.
  __mmask8 step = act & static_cast<__mmask8>(~skip);
  const __m512i stepped = _mm512_add_epi64(g.packed, inc);
  g.packed = _mm512_mask_mov_epi64(g.packed, step, stepped);
  const __mmask8 out = step & _mm512_test_epi64_mask(stepped, _mm512_set1_epi64(kGuards));
  g.left |= out;
  act &= static_cast<__mmask8>(~out);
  step &= static_cast<__mmask8>(~out);
  g.cell = _mm512_mask_add_epi64(g.cell, step, g.cell, dc);
  g.tx = _mm512_mask_add_epi64(g.tx, step & sx, g.tx, g.dtx);
  g.ty = _mm512_mask_add_epi64(g.ty, step & sy, g.ty, g.dty);
  g.tz = _mm512_mask_add_epi64(g.tz, step & sz, g.tz, g.dtz);
  g.act = act;
}

// After every lane of `g` ended: |M_r| of its rays, and their notes applied ray after ray, in
// visit order.
VANTAGE_AVX512 inline void finishLanes(const Lanes& g, UniqueWalk& u) {
  const __m512i field_mask = _mm512_set1_epi64(kFieldMask);
  // Every field advanced by one per cell; a walk that left the grid advanced once more.
  __m512i advanced = _mm512_setzero_si512();
  for (int a = 0; a < 3; ++a) {
    const __m512i now = _mm512_and_si512(_mm512_srli_epi64(g.packed, kFieldBits * a), field_mask);
    const __m512i then = _mm512_and_si512(_mm512_srli_epi64(g.packed_start, kFieldBits * a), field_mask);
    advanced = _mm512_add_epi64(advanced, _mm512_sub_epi64(now, then));
  }
  advanced = _mm512_mask_add_epi64(advanced, g.valid & static_cast<__mmask8>(~g.left), advanced,
                                   _mm512_set1_epi64(1));
  u.steps += _mm512_reduce_add_epi64(_mm512_maskz_mov_epi64(g.valid, advanced));
  alignas(64) double sig[8], oa[8], uv[8];
  _mm512_store_pd(sig, g.sig);
  _mm512_store_pd(oa, g.oa);
  _mm512_store_pd(uv, g.uv);
  for (int l = 0; l < g.lanes; ++l) {  // (all zero in the unique-cell walk)
    u.sig += sig[l];
    u.oa += oa[l];
    u.uv += uv[l];
  }
  alignas(64) std::int64_t count[8];
  _mm512_store_si512(count, g.count);
  // Locals, not u's fields: the byte stores to the marks may alias anything, so sums kept in u
  // would go to memory and back on every note.
  std::uint8_t* const marks = u.marks;
  const std::uint8_t gen = u.gen;
  double fig = u.fig;
  std::int64_t unknown = 0, vuv = 0, occupied = 0, rsv = 0;
  for (int l = 0; l < g.lanes; ++l) {
    const std::int64_t* ev = g.events + l * u.capacity;
    for (std::int64_t e = 0; e < count[l]; ++e) {
      const std::size_t c = static_cast<std::size_t>(ev[e] >> 2);
      const int kind = static_cast<int>(ev[e] & 3);
      const bool fresh = marks[c] != gen;
      marks[c] = gen;
      if (kind == 1) {
        if (fresh) {
          fig += u.ent[c];
          ++unknown;
          vuv += (u.flags[c] & map::kFlagVisibleUnknown) != 0;
        }
      } else {
        occupied += fresh;
        rsv += kind == 3;
        if (u.unseen != nullptr && u.unseen[c] != 0) {
          const auto cell = static_cast<std::int64_t>(c);
          const int face = entryFace(*u.starts, static_cast<std::size_t>(g.base + l), cell, u.nx, u.nxy);
          if (face >= 0 && (u.unseen[c] >> face & 1u) != 0) u.face_hits->push_back(cell);
        }
      }
    }
  }
  u.fig = fig;
  u.unknown += unknown;
  u.vuv += vuv;
  u.occupied += occupied;
  u.rsv += rsv;
}

// The walk of a row's rays, sixteen at a time in two groups of eight lanes whose visits
// interleave (each visit waits on gathers; two independent groups overlap those waits): kAll,
// every field (traceFast<true, false>); else the unique-cell walk with free-space skipping
// (traceFast<false, true>). Every lane takes exactly the scalar walk's decisions. The lanes note
// the non-free cells they visit and, once a pair of groups has ended, the notes are applied and
// the per-ray sums added ray after ray, so the marks and the sums see the cells in the scalar
// walk's order and give its bits. u.events holds 16 lanes' notes.
template <bool kAll, bool kTouched>
VANTAGE_AVX512 void walkRowAvx512(UniqueWalk& u, const detail::RayStarts& st, int walks) {
  Lanes a, b;
  a.events = u.events;
  b.events = u.events + 8 * u.capacity;
  a.lane_offset = b.lane_offset =
      _mm512_mullo_epi64(_mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7), _mm512_set1_epi64(u.capacity));
  for (int base = 0; base < walks; base += 16) {
    const int na = walks - base < 8 ? walks - base : 8;
    const int nb = walks - base - na < 8 ? walks - base - na : 8;
    loadLanes(a, st, base, na, u.cells);
    if (nb > 0)
      loadLanes(b, st, base + 8, nb, u.cells);
    else
      b.valid = b.act = 0, b.lanes = 0;
    while (a.act | b.act) {
      u.visits +=
          __builtin_popcount(static_cast<unsigned>(a.act)) + __builtin_popcount(static_cast<unsigned>(b.act));
      if (a.act) visitLanes<kAll, kTouched>(a, u);
      if (b.act) visitLanes<kAll, kTouched>(b, u);
    }
    finishLanes(a, u);
    if (nb > 0) finishLanes(b, u);
  }
}
template VANTAGE_AVX512 void walkRowAvx512<false, false>(UniqueWalk&, const RayStarts&, int);
template VANTAGE_AVX512 void walkRowAvx512<false, true>(UniqueWalk&, const RayStarts&, int);
template VANTAGE_AVX512 void walkRowAvx512<true, false>(UniqueWalk&, const RayStarts&, int);
template VANTAGE_AVX512 void walkRowAvx512<true, true>(UniqueWalk&, const RayStarts&, int);
#pragma GCC diagnostic pop
#undef VANTAGE_AVX512
#endif

}  // namespace vantage::metrics::detail
