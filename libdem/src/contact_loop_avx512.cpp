// The contact loop eight pairs at a time with AVX-512F (see contact_loop.hpp for why it gives
// the scalar loop's bits). This file is compiled with -ffp-contract=off: GCC would otherwise
// fuse the intrinsics' multiplies and adds into FMAs, which round differently.
//
// Per call: copy the grains into one 64-byte record each (sx, sy, vx, vy, omega, radius). Per
// chunk of 256 pairs, a vector pass over blocks of eight pairs: load both grains' records and
// transpose them into lanes (cheaper than twelve gathers), compute the pair geometry and the
// contact law in lanes (the law of contact_law.hpp, operation for operation), write the pair
// history back with masks and compress the touching lanes' force, torque and stress terms into
// buffers; then a scalar pass scatters those in pair order (two lanes of a block often share a
// grain, so the scatter cannot be a vector one, and the sums must keep their order). The vector
// blocks of a chunk do not depend on each other, so the CPU overlaps their long latency chains.
#include "contact_loop.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define FEMDEM_HAVE_AVX512_KERNEL 1
// GCC 12's avx512fintrin.h starts some intrinsics from an "undefined" register, which
// -Wmaybe-uninitialized reports inside the header; the values are never read.
#if !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <immintrin.h>
#else
#define FEMDEM_HAVE_AVX512_KERNEL 0
#endif

namespace femdem::dem::detail {

#if FEMDEM_HAVE_AVX512_KERNEL

namespace {

#define FEMDEM_AVX512 __attribute__((target("avx512f")))

// minimum_image() in lanes: (ds - [ds > 0.5]) + [ds < -0.5], the same two roundings.
FEMDEM_AVX512 inline __m512d minimum_image8(__m512d ds) {
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __mmask8 above = _mm512_cmp_pd_mask(ds, _mm512_set1_pd(0.5), _CMP_GT_OQ);
  const __mmask8 below = _mm512_cmp_pd_mask(ds, _mm512_set1_pd(-0.5), _CMP_LT_OQ);
  return _mm512_add_pd(_mm512_sub_pd(ds, _mm512_mask_blend_pd(above, zero, one)),
                       _mm512_mask_blend_pd(below, zero, one));
}

FEMDEM_AVX512 inline __m512d negate8(__m512d x) {
  return _mm512_castsi512_pd(
      _mm512_xor_si512(_mm512_castpd_si512(x), _mm512_set1_epi64(INT64_MIN)));
}

FEMDEM_AVX512 inline __m512d abs8(__m512d x) {
  return _mm512_castsi512_pd(
      _mm512_and_si512(_mm512_castpd_si512(x), _mm512_set1_epi64(INT64_MAX)));
}

// std::copysign(magnitude, sign) in lanes.
FEMDEM_AVX512 inline __m512d copysign8(__m512d magnitude, __m512d sign) {
  const __m512i sign_bit = _mm512_set1_epi64(INT64_MIN);
  return _mm512_castsi512_pd(
      _mm512_or_si512(_mm512_andnot_si512(sign_bit, _mm512_castpd_si512(magnitude)),
                      _mm512_and_si512(sign_bit, _mm512_castpd_si512(sign))));
}

// Compress the lanes of `mask` to the front and store all eight (the buffer has room).
FEMDEM_AVX512 inline void compress_store(double* out, __mmask8 mask, __m512d value) {
  _mm512_storeu_pd(out, _mm512_maskz_compress_pd(mask, value));
}

// One grain's data for the vector pass, one cache line: gathering six fields of eight grains
// costs twelve gathers per block; eight aligned loads and a transpose are cheaper.
struct alignas(64) GrainRecord {
  double sx, sy, vx, vy, omega, radius, unused[2];
};

// The fields of eight grains' records, lane l = grain index[l]: sx, sy, vx, vy, omega, radius.
struct GrainFields {
  __m512d sx, sy, vx, vy, omega, radius;
};

// out[k] lane l = in[l] lane k: pairs of rows, then 2 x 2 blocks, then 4 x 4 halves.
FEMDEM_AVX512 inline void transpose8x8(const __m512d* in, __m512d* out) {
  const __m512d t0 = _mm512_unpacklo_pd(in[0], in[1]), t1 = _mm512_unpackhi_pd(in[0], in[1]);
  const __m512d t2 = _mm512_unpacklo_pd(in[2], in[3]), t3 = _mm512_unpackhi_pd(in[2], in[3]);
  const __m512d t4 = _mm512_unpacklo_pd(in[4], in[5]), t5 = _mm512_unpackhi_pd(in[4], in[5]);
  const __m512d t6 = _mm512_unpacklo_pd(in[6], in[7]), t7 = _mm512_unpackhi_pd(in[6], in[7]);
  const __m512i low_pairs = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i high_pairs = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  const __m512d u04 = _mm512_permutex2var_pd(t0, low_pairs, t2);  // elements 0, 4 of rows 0-3
  const __m512d u26 = _mm512_permutex2var_pd(t0, high_pairs, t2);
  const __m512d u15 = _mm512_permutex2var_pd(t1, low_pairs, t3);
  const __m512d u37 = _mm512_permutex2var_pd(t1, high_pairs, t3);
  const __m512d w04 = _mm512_permutex2var_pd(t4, low_pairs, t6);  // the same, rows 4-7
  const __m512d w26 = _mm512_permutex2var_pd(t4, high_pairs, t6);
  const __m512d w15 = _mm512_permutex2var_pd(t5, low_pairs, t7);
  const __m512d w37 = _mm512_permutex2var_pd(t5, high_pairs, t7);
  out[0] = _mm512_shuffle_f64x2(u04, w04, 0x44);
  out[4] = _mm512_shuffle_f64x2(u04, w04, 0xEE);
  out[2] = _mm512_shuffle_f64x2(u26, w26, 0x44);
  out[6] = _mm512_shuffle_f64x2(u26, w26, 0xEE);
  out[1] = _mm512_shuffle_f64x2(u15, w15, 0x44);
  out[5] = _mm512_shuffle_f64x2(u15, w15, 0xEE);
  out[3] = _mm512_shuffle_f64x2(u37, w37, 0x44);
  out[7] = _mm512_shuffle_f64x2(u37, w37, 0xEE);
}

FEMDEM_AVX512 inline GrainFields load_grains(const GrainRecord* records,
                                             const std::uint32_t* index) {
  __m512d rows[8], fields[8];
  for (int l = 0; l < 8; ++l) rows[l] = _mm512_load_pd(&records[index[l]].sx);
  transpose8x8(rows, fields);
  return GrainFields{fields[0], fields[1], fields[2], fields[3], fields[4], fields[5]};
}

// The records of all grains from the state's arrays, eight grains per transpose.
FEMDEM_AVX512 void build_records(const ContactLoopInput& in, GrainRecord* records) {
  std::size_t g = 0;
  for (; g + 8 <= in.grains; g += 8) {
    const __m512d columns[8] = {_mm512_loadu_pd(in.sx + g),    _mm512_loadu_pd(in.sy + g),
                                _mm512_loadu_pd(in.vx + g),    _mm512_loadu_pd(in.vy + g),
                                _mm512_loadu_pd(in.omega + g), _mm512_loadu_pd(in.radius + g),
                                _mm512_setzero_pd(),           _mm512_setzero_pd()};
    __m512d rows[8];
    transpose8x8(columns, rows);
    for (int l = 0; l < 8; ++l) _mm512_store_pd(&records[g + l].sx, rows[l]);
  }
  for (; g < in.grains; ++g)
    records[g] =
        GrainRecord{in.sx[g], in.sy[g], in.vx[g], in.vy[g], in.omega[g], in.radius[g], {0.0, 0.0}};
}

template <bool kTrackEnergy>
FEMDEM_AVX512 void contact_loop_avx512_impl(const ContactLoopInput& in, double* __restrict fx,
                                            double* __restrict fy, double* __restrict tq,
                                            ContactLoopSums& sums) {
  const ContactConstants& m = in.constants;
  const __m512d h00 = _mm512_set1_pd(in.h00), h01 = _mm512_set1_pd(in.h01),
                h10 = _mm512_set1_pd(in.h10), h11 = _mm512_set1_pd(in.h11);
  const __m512d l00 = _mm512_set1_pd(in.l00), l01 = _mm512_set1_pd(in.l01),
                l10 = _mm512_set1_pd(in.l10), l11 = _mm512_set1_pd(in.l11);
  const __m512d dt = _mm512_set1_pd(in.dt);
  const __m512d normal_stiffness = _mm512_set1_pd(m.normal_stiffness);
  const __m512d tangential_step = _mm512_set1_pd(m.tangential_step);
  const __m512d friction_stiffness = _mm512_set1_pd(m.friction_stiffness);
  const __m512d cohesion_force = _mm512_set1_pd(m.cohesion_force);
  const __m512d minus_cohesion_force = _mm512_set1_pd(-m.cohesion_force);
  const __m512d half_inverse_kt = _mm512_set1_pd(m.half_inverse_kt);
  const __m512d max_overlap_fraction = _mm512_set1_pd(in.max_overlap_fraction);
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512i cemented_bit = _mm512_set1_epi64(kCemented);
  const __m512i touching_bit = _mm512_set1_epi64(kTouching);
  const __m512i sliding_bit = _mm512_set1_epi64(kSliding);

  ContactLoopSums acc;  // a local copy: the compiler keeps its members in registers
  __m512d overlap_excess = _mm512_set1_pd(-1.0);

  // The grains' records, rebuilt every call (a few hundred cache lines, per thread).
  thread_local std::vector<GrainRecord> records;
  records.resize(in.grains);
  build_records(in, records.data());

  // The touching lanes of a chunk of pairs, compressed (eight slots of slack: a compressed
  // store writes a whole vector). The vector pass over a chunk has no dependence between
  // blocks, so the CPU overlaps their long latency chains (loads, sqrt, division); the
  // scalar pass then scatters the chunk in pair order.
  constexpr std::size_t kChunk = 256;  // pairs, a multiple of 8 (the buffers stay in L1)
  static_assert(kChunk % 8 == 0, "blocks must start at multiples of 8 (the ledger lanes)");
  alignas(64) std::uint32_t grain_i[kChunk + 16], grain_j[kChunk + 16];
  alignas(64) double force_x[kChunk + 8], force_y[kChunk + 8], torque_i[kChunk + 8],
      torque_j[kChunk + 8];
  alignas(64) double p00[kChunk + 8], p01[kChunk + 8], p10[kChunk + 8], p11[kChunk + 8],
      branch2[kChunk + 8], damping_branch2[kChunk + 8];
  // The energy ledger's partial sums, lane l = pairs k with k mod 8 = l (blocks start at
  // multiples of 8), as the scalar loop's.
  __m512d slip_lanes = _mm512_setzero_pd(), bond_lanes = _mm512_setzero_pd(),
          dashpot_lanes = _mm512_setzero_pd();

  for (std::size_t chunk = 0; chunk < in.pairs; chunk += kChunk) {
    const std::size_t chunk_end = std::min(in.pairs, chunk + kChunk);
    std::size_t filled = 0;
    for (std::size_t k = chunk; k < chunk_end; k += 8) {
      const std::size_t lanes = std::min<std::size_t>(8, chunk_end - k);
      const __mmask8 valid = static_cast<__mmask8>(lanes == 8 ? 0xFF : (1u << lanes) - 1u);
      __m256i index_i, index_j;
      __m128i flag_bytes;
      if (lanes == 8) {
        index_i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in.first + k));
        index_j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in.second + k));
        flag_bytes = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(in.flags + k));
      } else {  // the tail: pad with grain 0 (a valid address); the lanes are masked out below
        alignas(32) std::uint32_t tail_i[8] = {}, tail_j[8] = {};
        alignas(16) std::uint8_t tail_flags[16] = {};
        std::memcpy(tail_i, in.first + k, lanes * sizeof(std::uint32_t));
        std::memcpy(tail_j, in.second + k, lanes * sizeof(std::uint32_t));
        std::memcpy(tail_flags, in.flags + k, lanes);
        index_i = _mm256_load_si256(reinterpret_cast<const __m256i*>(tail_i));
        index_j = _mm256_load_si256(reinterpret_cast<const __m256i*>(tail_j));
        flag_bytes = _mm_load_si128(reinterpret_cast<const __m128i*>(tail_flags));
      }
      alignas(32) std::uint32_t lane_i[8], lane_j[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(lane_i), index_i);
      _mm256_store_si256(reinterpret_cast<__m256i*>(lane_j), index_j);
      const GrainFields gi = load_grains(records.data(), lane_i);
      const GrainFields gj = load_grains(records.data(), lane_j);
      const __m512i flags_before = _mm512_cvtepu8_epi64(flag_bytes);
      const __m512d tangential_before = _mm512_maskz_loadu_pd(valid, in.tangential + k);
      const __m512d damping = _mm512_maskz_loadu_pd(valid, in.damping + k);

      const __m512d ri = gi.radius;
      const __m512d rj = gj.radius;
      const __m512d dsx = minimum_image8(_mm512_sub_pd(gj.sx, gi.sx));
      const __m512d dsy = minimum_image8(_mm512_sub_pd(gj.sy, gi.sy));
      const __m512d lx = _mm512_add_pd(_mm512_mul_pd(h00, dsx), _mm512_mul_pd(h01, dsy));
      const __m512d ly = _mm512_add_pd(_mm512_mul_pd(h10, dsx), _mm512_mul_pd(h11, dsy));
      const __m512d d2 = _mm512_add_pd(_mm512_mul_pd(lx, lx), _mm512_mul_pd(ly, ly));
      const __m512d rsum = _mm512_add_pd(ri, rj);
      // The scalar loop's `d2 >= rsum^2` is open (false for NaN: a NaN pair counts as touching).
      const __mmask8 open = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(rsum, rsum), _CMP_GE_OQ) & valid;
      const __mmask8 touch = static_cast<__mmask8>(~open & valid);
      const __mmask8 has_history = _mm512_test_epi64_mask(flags_before, flags_before);
      const __mmask8 cemented_before = _mm512_test_epi64_mask(flags_before, cemented_bit);
      const __mmask8 forget = open & has_history;
      acc.broken_opening +=
          static_cast<std::uint64_t>(__builtin_popcount(forget & cemented_before));

      const __m512d dist = _mm512_sqrt_pd(d2);
      const __m512d overlap = _mm512_sub_pd(rsum, dist);
      overlap_excess =
          _mm512_mask_max_pd(overlap_excess, touch, overlap_excess,
                             _mm512_sub_pd(overlap, _mm512_mul_pd(max_overlap_fraction, rsum)));
      const __m512d inv_dist = _mm512_div_pd(one, dist);
      const __m512d nx = _mm512_mul_pd(lx, inv_dist), ny = _mm512_mul_pd(ly, inv_dist);
      const __m512d rvx =
          _mm512_add_pd(_mm512_add_pd(_mm512_sub_pd(gj.vx, gi.vx), _mm512_mul_pd(l00, lx)),
                        _mm512_mul_pd(l01, ly));
      const __m512d rvy =
          _mm512_add_pd(_mm512_add_pd(_mm512_sub_pd(gj.vy, gi.vy), _mm512_mul_pd(l10, lx)),
                        _mm512_mul_pd(l11, ly));
      const __m512d normal_velocity = _mm512_add_pd(_mm512_mul_pd(rvx, nx), _mm512_mul_pd(rvy, ny));
      const __m512d spin = _mm512_add_pd(_mm512_mul_pd(gi.omega, ri), _mm512_mul_pd(gj.omega, rj));
      const __m512d tangential_velocity = _mm512_sub_pd(
          _mm512_add_pd(_mm512_mul_pd(negate8(rvx), ny), _mm512_mul_pd(rvy, nx)), spin);

      // contact_step(), lane by lane.
      const __m512d elastic = _mm512_mul_pd(normal_stiffness, overlap);
      const __m512d trial =
          _mm512_sub_pd(tangential_before, _mm512_mul_pd(tangential_step, tangential_velocity));
      const __m512d limit = _mm512_mul_pd(friction_stiffness, overlap);
      const __mmask8 slide = _mm512_cmp_pd_mask(abs8(trial), limit, _CMP_GT_OQ);
      const __m512d clipped = copysign8(limit, trial);
      const __m512d tangential_force = _mm512_mask_blend_pd(slide, trial, clipped);
      const __mmask8 bond_breaks = slide & cemented_before;
      const __mmask8 cemented_after = cemented_before & static_cast<__mmask8>(~slide);
      acc.broken_sliding += static_cast<std::uint64_t>(__builtin_popcount(bond_breaks & touch));
      __m512i flags_after =
          _mm512_or_si512(_mm512_and_si512(flags_before, cemented_bit), touching_bit);
      flags_after = _mm512_mask_or_epi64(flags_after, slide, flags_after, sliding_bit);
      flags_after = _mm512_mask_andnot_epi64(flags_after, bond_breaks, cemented_bit, flags_after);
      const __m512d normal_force =
          _mm512_sub_pd(_mm512_sub_pd(elastic, _mm512_mul_pd(damping, normal_velocity)),
                        _mm512_mask_blend_pd(cemented_after, zero, cohesion_force));

      // The pair history: touching lanes take the law's, opened ones are forgotten.
      _mm512_mask_storeu_pd(in.tangential + k, touch, tangential_force);
      _mm512_mask_storeu_pd(in.tangential + k, forget, zero);
      __m512i flags_out = _mm512_mask_blend_epi64(touch, flags_before, flags_after);
      flags_out = _mm512_mask_blend_epi64(forget, flags_out, _mm512_setzero_si512());
      const __m128i flag_bytes_out = _mm512_cvtepi64_epi8(flags_out);
      if (lanes == 8) {
        _mm_storel_epi64(reinterpret_cast<__m128i*>(in.flags + k), flag_bytes_out);
      } else {
        alignas(16) std::uint8_t tail_flags[16];
        _mm_store_si128(reinterpret_cast<__m128i*>(tail_flags), flag_bytes_out);
        std::memcpy(in.flags + k, tail_flags, lanes);
      }

      // Forces, torques and the stress terms of the touching lanes, compressed.
      const __m512d fxk =
          _mm512_sub_pd(_mm512_mul_pd(normal_force, nx), _mm512_mul_pd(tangential_force, ny));
      const __m512d fyk =
          _mm512_add_pd(_mm512_mul_pd(normal_force, ny), _mm512_mul_pd(tangential_force, nx));
      const auto touch16 = static_cast<__mmask16>(touch);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(grain_i + filled),
                          _mm512_castsi512_si256(_mm512_maskz_compress_epi32(
                              touch16, _mm512_castsi256_si512(index_i))));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(grain_j + filled),
                          _mm512_castsi512_si256(_mm512_maskz_compress_epi32(
                              touch16, _mm512_castsi256_si512(index_j))));
      compress_store(force_x + filled, touch, fxk);
      compress_store(force_y + filled, touch, fyk);
      compress_store(torque_i + filled, touch, _mm512_mul_pd(ri, tangential_force));
      compress_store(torque_j + filled, touch, _mm512_mul_pd(rj, tangential_force));
      compress_store(p00 + filled, touch, _mm512_mul_pd(fxk, lx));
      compress_store(p01 + filled, touch, _mm512_mul_pd(fxk, ly));
      compress_store(p10 + filled, touch, _mm512_mul_pd(fyk, lx));
      compress_store(p11 + filled, touch, _mm512_mul_pd(fyk, ly));
      compress_store(branch2 + filled, touch, d2);
      compress_store(damping_branch2 + filled, touch, _mm512_mul_pd(damping, d2));
      if constexpr (kTrackEnergy) {
        // (f_before + f_after)(f_trial - f_after) / (2 kt) on sliding lanes, else 0.
        const __m512d slip = _mm512_maskz_mul_pd(
            slide,
            _mm512_mul_pd(_mm512_add_pd(tangential_before, clipped), _mm512_sub_pd(trial, clipped)),
            half_inverse_kt);
        slip_lanes = _mm512_mask_add_pd(slip_lanes, touch, slip_lanes, slip);
        bond_lanes =
            _mm512_mask_add_pd(bond_lanes, touch, bond_lanes,
                               _mm512_maskz_mul_pd(bond_breaks, minus_cohesion_force, overlap));
        dashpot_lanes = _mm512_mask_add_pd(
            dashpot_lanes, touch, dashpot_lanes,
            _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(damping, normal_velocity), normal_velocity),
                          dt));
      }

      filled += static_cast<std::size_t>(__builtin_popcount(touch));
    }
    // The scalar pass: scatter and stress sums in pair order.
    for (std::size_t c = 0; c < filled; ++c) {
      const std::uint32_t i = grain_i[c], j = grain_j[c];
      fx[j] += force_x[c];
      fy[j] += force_y[c];
      fx[i] -= force_x[c];
      fy[i] -= force_y[c];
      tq[i] -= torque_i[c];
      tq[j] -= torque_j[c];
      acc.s00 += p00[c];
      acc.s01 += p01[c];
      acc.s10 += p10[c];
      acc.s11 += p11[c];
      acc.branch_sum += branch2[c];
      acc.damping_branch_sum += damping_branch2[c];
    }
    acc.touching += filled;
  }
  acc.overlap_excess = _mm512_reduce_max_pd(overlap_excess);
  if constexpr (kTrackEnergy) {
    alignas(64) double lanes[8];
    _mm512_store_pd(lanes, slip_lanes);
    acc.friction_loss = lane_sum(lanes);
    _mm512_store_pd(lanes, bond_lanes);
    acc.breakage = lane_sum(lanes);
    _mm512_store_pd(lanes, dashpot_lanes);
    acc.damping_loss = lane_sum(lanes);
  }
  sums = acc;
}

}  // namespace

bool avx512_contact_loop_available() {
  static const bool available = __builtin_cpu_supports("avx512f");
  return available;
}

template <bool kTrackEnergy>
void contact_loop_avx512(const ContactLoopInput& in, double* fx, double* fy, double* tq,
                         ContactLoopSums& sums) {
  contact_loop_avx512_impl<kTrackEnergy>(in, fx, fy, tq, sums);
}

#else  // no x86-64 vector kernel in this build

bool avx512_contact_loop_available() {
  return false;
}

template <bool kTrackEnergy>
void contact_loop_avx512(const ContactLoopInput& in, double* fx, double* fy, double* tq,
                         ContactLoopSums& sums) {
  contact_loop_scalar<kTrackEnergy>(in, fx, fy, tq, sums);
}

#endif

template void contact_loop_avx512<true>(const ContactLoopInput&, double*, double*, double*,
                                        ContactLoopSums&);
template void contact_loop_avx512<false>(const ContactLoopInput&, double*, double*, double*,
                                         ContactLoopSums&);

}  // namespace femdem::dem::detail
