//! The disc–disc law (P2–P15, P23–P25) for eight candidate pairs at a time, in AVX-512
//! registers: the pairs of a group of consecutive rows, one pair per lane, whatever row each
//! belongs to. Used by the sweep ([`crate::sweep`]) for discs all alike with shared
//! coefficients and the normal force from the overlap.
//!
//! Each lane does the operations of the scalar law (`sweep::pair_law` with
//! [`crate::contact::cundall_strack::law`]) in the same order, and IEEE 754 fixes the result of
//! each (square root and division included); its branches become per-lane selects that pick the
//! value the scalar branch would compute. The results are thus the same bits, which the
//! determinism tests check against the portable sweep.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

use crate::contact::store::ContactState;
use crate::math::Vec2;

/// What the eight-lane law needs besides the discs: the shared radius and coefficients.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LaneLaw {
    /// Disc radius R (m).
    pub r: f64,
    /// Contact distance R + R (m).
    pub touch: f64,
    /// Its square (m²).
    pub touch2: f64,
    /// k_n (N/m).
    pub k_n: f64,
    /// c_n (N s/m).
    pub c_n: f64,
    /// k_s Δt (N s/m).
    pub ks_dt: f64,
    /// c_s (N s/m).
    pub c_s: f64,
    /// tan φ_μ.
    pub friction: f64,
    /// Cohesion c (N).
    pub cohesion: f64,
    /// Whether the normal force is clamped at 0 (no tension).
    pub no_tension: bool,
    /// Overlaps above this (m) may be past the diagnosis limit (`SweepInput::overlap_floor`).
    pub overlap_floor: f64,
}

/// The group's pairs, one per lane: `rows[k]` and `js[k] - i0` are pair k's first and second
/// disc in the block's arrays `x`, `v`, `omega` (m, m/s, rad/s). Writes each pair's state
/// (history, force on the first disc, F_s + D_s; all zero when not touching) into `states[k]`
/// and its overlap δ (m, or −1 when not touching) into `overlap[k]`; `out` receives the force
/// on the first disc and F_s + D_s again, pair by pair in three arrays (x, y, F_s + D_s; zero
/// when not touching), for the sums that follow (read back element by element, which vector
/// stores forward to and scatters do not). Returns whether any pair touches, and whether an
/// overlap exceeds `law.overlap_floor`.
///
/// `HELD`: a pair whose second disc's index is `held.1` or more (a held disc, numbered last)
/// takes the coefficients of `held.0` (those of a free and a held disc) instead of `law`'s;
/// radius and contact distance are `law`'s for every pair. Without `HELD`, `held` is not read.
///
/// Panics if a disc index is outside the block (the neighbour list guarantees it is not), if
/// the slices disagree in length, or if the block has 2²⁹ discs or more.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl")]
#[allow(clippy::too_many_arguments)]
// Kept out of line: inlined into the sweep's group loop, the `HELD` compilation ran 11 % slower
// (`bench/held`, lanes always), and the open-box cases gained nothing (2026-12-15).
#[inline(never)]
pub(crate) fn pairs<const HELD: bool>(
    law: &LaneLaw,
    held: (&LaneLaw, u32),
    x: &[Vec2],
    v: &[Vec2],
    omega: &[f64],
    js: &[u32],
    rows: &[u32],
    i0: usize,
    states: &mut [ContactState],
    overlap: &mut [f64],
    out: [&mut [f64]; 3],
) -> (bool, bool) {
    let (n, np) = (x.len(), js.len());
    assert!(v.len() == n && omega.len() == n && n < 1 << 29);
    assert!(rows.len() >= np && states.len() == np && overlap.len() >= np);
    let [out_x, out_y, out_t] = out;
    assert!(out_x.len() >= np && out_y.len() >= np && out_t.len() >= np);
    // ContactState is repr(C): f_s, force.x, force.y, f_t at 8-byte offsets 0, 1, 2, 3.
    const _: () = assert!(std::mem::size_of::<ContactState>() == 32);
    const _: () = assert!(std::mem::offset_of!(ContactState, f_s) == 0);
    const _: () = assert!(std::mem::offset_of!(ContactState, force) == 8);
    const _: () = assert!(std::mem::offset_of!(ContactState, f_t) == 24);
    const _: () = assert!(std::mem::size_of::<Vec2>() == 16);
    let (xp, vp) = (x.as_ptr() as *const f64, v.as_ptr() as *const f64);
    let sp = states.as_mut_ptr() as *mut f64;
    let sign = _mm512_set1_epi64(i64::MIN);
    let zero = _mm512_setzero_pd();
    let set = _mm512_set1_pd;
    let (r, touch, touch2) = (set(law.r), set(law.touch), set(law.touch2));
    let (k_n, c_n, ks_dt, c_s) = (set(law.k_n), set(law.c_n), set(law.ks_dt), set(law.c_s));
    let (friction, cohesion, one) = (set(law.friction), set(law.cohesion), set(1.0));
    let (h_law, held_from) = (held.0, _mm256_set1_epi32(held.1 as i32));
    let (h_k_n, h_c_n, h_ks_dt) = (set(h_law.k_n), set(h_law.c_n), set(h_law.ks_dt));
    let (h_c_s, h_friction, h_cohesion) =
        (set(h_law.c_s), set(h_law.friction), set(h_law.cohesion));
    let nd = _mm256_set1_epi32(n as i32);
    let base = _mm256_set1_epi32(i0 as i32);
    let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let floor = set(law.overlap_floor);
    let (mut past, mut touching): (__mmask8, __mmask8) = (0, 0);
    let neg = |a: __m512d| _mm512_castsi512_pd(_mm512_xor_epi64(_mm512_castpd_si512(a), sign));
    for k in (0..np).step_by(8) {
        let m: __mmask8 = if np - k >= 8 {
            0xff
        } else {
            (1u8 << (np - k)) - 1
        };
        // SAFETY (all loads, gathers and scatters below): the masked loads read js[k..] and
        // rows[k..] only in the lanes of `m`, all below np ≤ their lengths (asserted above;
        // AVX-512 masked loads do not touch masked-off elements). Each gathered disc index is
        // < n, checked in `bad` (a negative j − i0 wraps to a large unsigned one), so
        // 2·index + 1 < 2n indexes x and v (2n f64 each) and index < n indexes omega; state
        // offsets 4(k + lane) + 3 < 4 np index `states` (4 np f64) in the lanes of `m` (all
        // eight when m = 0xff, for the plain loads of 4k .. 4k + 32), and
        // the masked stores write `overlap` and `out` only below np ≤ their lengths.
        let (jb, ja) = unsafe {
            (
                _mm256_maskz_loadu_epi32(m, js.as_ptr().add(k) as *const i32),
                _mm256_maskz_loadu_epi32(m, rows.as_ptr().add(k) as *const i32),
            )
        };
        let lb = _mm256_sub_epi32(jb, base);
        let bad = _mm256_mask_cmpge_epu32_mask(m, lb, nd) | _mm256_mask_cmpge_epu32_mask(m, ja, nd);
        assert!(bad == 0, "a pair's disc lies outside the block");
        let (xa2, xb2) = (_mm256_slli_epi32(ja, 1), _mm256_slli_epi32(lb, 1));
        let s4 = _mm256_slli_epi32(_mm256_add_epi32(_mm256_set1_epi32(k as i32), lane), 2);
        let g =
            |idx: __m256i, p: *const f64| unsafe { _mm512_mask_i32gather_pd::<8>(zero, m, idx, p) };
        let (xax, xay, xbx, xby) =
            unsafe { (g(xa2, xp), g(xa2, xp.add(1)), g(xb2, xp), g(xb2, xp.add(1))) };
        // d = x_b − x_a, |d|² = d.x d.x + d.y d.y; touching unless |d|² ≥ (R_a + R_b)².
        let (dx, dy) = (_mm512_sub_pd(xbx, xax), _mm512_sub_pd(xby, xay));
        let dist2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
        let t = m & _mm512_cmp_pd_mask::<_CMP_NGE_UQ>(dist2, touch2);
        touching |= t;
        if t == 0 {
            // No pair of these eight touches (most of them while discs fall): all cleared.
            unsafe {
                for off in 0..4 {
                    _mm512_mask_i32scatter_pd::<8>(sp.add(off), m, s4, zero);
                }
                _mm512_mask_storeu_pd(overlap.as_mut_ptr().add(k), m, set(-1.0));
                _mm512_mask_storeu_pd(out_x.as_mut_ptr().add(k), m, zero);
                _mm512_mask_storeu_pd(out_y.as_mut_ptr().add(k), m, zero);
                _mm512_mask_storeu_pd(out_t.as_mut_ptr().add(k), m, zero);
            }
            continue;
        }
        let (vax, vay, vbx, vby, oma, omb, fs_old) = unsafe {
            (
                g(xa2, vp),
                g(xa2, vp.add(1)),
                g(xb2, vp),
                g(xb2, vp.add(1)),
                g(ja, omega.as_ptr()),
                g(lb, omega.as_ptr()),
                if m == 0xff {
                    // Eight whole states, contiguous: plain loads (which, unlike gathers, the
                    // hardware prefetcher follows), their F_s picked out in registers.
                    let z = |q: usize| _mm512_loadu_pd(sp.add(4 * k + 8 * q));
                    let pick = _mm512_setr_epi64(0, 4, 8, 12, 0, 4, 8, 12);
                    let lo = _mm512_permutex2var_pd(z(0), pick, z(1));
                    let hi = _mm512_permutex2var_pd(z(2), pick, z(3));
                    _mm512_shuffle_f64x2::<0x44>(lo, hi)
                } else {
                    g(s4, sp as *const f64)
                },
            )
        };
        // |d| and 1/|d| = |d|·(1/|d|²) (P3), overlap δ = R_a + R_b − |d| (P2).
        let dist = _mm512_sqrt_pd(dist2);
        let inv = _mm512_mul_pd(dist, _mm512_div_pd(one, dist2));
        let (ex, ey) = (_mm512_mul_pd(dx, inv), _mm512_mul_pd(dy, inv));
        let nex = neg(ex); // t = (e.y, −e.x) (P4)
        let ov = _mm512_sub_pd(touch, dist);
        // v_n = Δv·e (P6), v_s = Δv·t − (ω_a R + ω_b R) (P7).
        let (dvx, dvy) = (_mm512_sub_pd(vax, vbx), _mm512_sub_pd(vay, vby));
        let v_n = _mm512_add_pd(_mm512_mul_pd(dvx, ex), _mm512_mul_pd(dvy, ey));
        let dot_t = _mm512_add_pd(_mm512_mul_pd(dvx, ey), _mm512_mul_pd(dvy, nex));
        let spin = _mm512_add_pd(_mm512_mul_pd(oma, r), _mm512_mul_pd(omb, r));
        let v_s = _mm512_sub_pd(dot_t, spin);
        // The coefficients of each lane's pair: with a held second disc, those of `held`.
        let (k_n, c_n, ks_dt, c_s, friction, cohesion) = if HELD {
            let h = _mm256_mask_cmpge_epu32_mask(m, jb, held_from);
            let pick = |free: __m512d, held: __m512d| _mm512_mask_blend_pd(h, free, held);
            (
                pick(k_n, h_k_n),
                pick(c_n, h_c_n),
                pick(ks_dt, h_ks_dt),
                pick(c_s, h_c_s),
                pick(friction, h_friction),
                pick(cohesion, h_cohesion),
            )
        } else {
            (k_n, c_n, ks_dt, c_s, friction, cohesion)
        };
        // F_n = k_n δ + c_n v_n, clamped at 0 without tension (P10, P23).
        let spring_n = _mm512_mul_pd(k_n, ov);
        let mut normal = _mm512_add_pd(spring_n, _mm512_mul_pd(c_n, v_n));
        if law.no_tension {
            let pulling = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(normal, zero);
            normal = _mm512_mask_blend_pd(pulling, normal, zero);
        }
        // F_s = F_s + k_s Δt v_s (P12), limited to F_n tan φ + c (P14) with its sign.
        let trial = _mm512_add_pd(fs_old, _mm512_mul_pd(v_s, ks_dt));
        let limit = _mm512_add_pd(_mm512_mul_pd(spring_n, friction), cohesion);
        let sliding = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(_mm512_abs_pd(trial), limit);
        let clamped = _mm512_castsi512_pd(_mm512_ternarylogic_epi64::<0xCA>(
            sign,
            _mm512_castpd_si512(trial),
            _mm512_castpd_si512(limit),
        ));
        let fs_new = _mm512_mask_blend_pd(sliding, trial, clamped);
        let damped = _mm512_add_pd(trial, _mm512_mul_pd(c_s, v_s)); // F_s + D_s (P24)
        let tang = _mm512_mask_blend_pd(sliding, damped, fs_new);
        // Force on the first disc: −F_n e − (F_s + D_s) t (P15).
        let nn = neg(normal);
        let fx = _mm512_sub_pd(_mm512_mul_pd(nn, ex), _mm512_mul_pd(tang, ey));
        let fy = _mm512_sub_pd(_mm512_mul_pd(nn, ey), _mm512_mul_pd(tang, nex));
        // Pairs not touching: state cleared (history dropped), overlap −1.
        let keep = |a: __m512d| _mm512_maskz_mov_pd(t, a);
        let ov_out = _mm512_mask_blend_pd(t, set(-1.0), ov);
        past |= _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(t, ov, floor);
        unsafe {
            let s = |off: usize, a: __m512d| {
                _mm512_mask_i32scatter_pd::<8>(sp.add(off), m, s4, a);
            };
            let (fx, fy, tang) = (keep(fx), keep(fy), keep(tang));
            if m == 0xff {
                // Eight whole states, contiguous: transposed in registers, four stores.
                let rows = transpose(keep(fs_new), fx, fy, tang);
                for (q, row) in rows.into_iter().enumerate() {
                    _mm512_storeu_pd(sp.add(4 * k + 8 * q), row);
                }
            } else {
                s(0, keep(fs_new));
                s(1, fx);
                s(2, fy);
                s(3, tang);
            }
            _mm512_mask_storeu_pd(overlap.as_mut_ptr().add(k), m, ov_out);
            _mm512_mask_storeu_pd(out_x.as_mut_ptr().add(k), m, fx);
            _mm512_mask_storeu_pd(out_y.as_mut_ptr().add(k), m, fy);
            _mm512_mask_storeu_pd(out_t.as_mut_ptr().add(k), m, tang);
        }
    }
    (touching != 0, past != 0)
}

/// Four vectors a, b, c, d of eight lanes as eight rows (a_k, b_k, c_k, d_k), two per vector.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl")]
fn transpose(a: __m512d, b: __m512d, c: __m512d, d: __m512d) -> [__m512d; 4] {
    // 128-bit lanes L0..L3 of t0 hold (a0 b0) (a2 b2) (a4 b4) (a6 b6), of t1 the odd k.
    let (t0, t1) = (_mm512_unpacklo_pd(a, b), _mm512_unpackhi_pd(a, b));
    let (t2, t3) = (_mm512_unpacklo_pd(c, d), _mm512_unpackhi_pd(c, d));
    let u0 = _mm512_shuffle_f64x2::<0x44>(t0, t2); // t0.L0 t0.L1 t2.L0 t2.L1
    let u1 = _mm512_shuffle_f64x2::<0x44>(t1, t3);
    let u2 = _mm512_shuffle_f64x2::<0xEE>(t0, t2); // t0.L2 t0.L3 t2.L2 t2.L3
    let u3 = _mm512_shuffle_f64x2::<0xEE>(t1, t3);
    [
        _mm512_shuffle_f64x2::<0x88>(u0, u1), // (a0 b0) (c0 d0) (a1 b1) (c1 d1)
        _mm512_shuffle_f64x2::<0xDD>(u0, u1),
        _mm512_shuffle_f64x2::<0x88>(u2, u3),
        _mm512_shuffle_f64x2::<0xDD>(u2, u3),
    ]
}
