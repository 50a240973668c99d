//! The event-free step as one matrix–vector product.
//!
//! Most internal steps cross no transition. Such a step needs the end state Φ·x and, to prove
//! that nothing crossed, the mode's event quantity and its rate at both ends. All of these are
//! linear in x, so one precomputed 10×6 matrix per mode family and a constant column per mode
//! give them in 60 multiply–adds (x[ONE] = 1 multiplies the constant column).

use crate::scalar::Real;
use crate::system::{Family, Mode, N, ONE};
use nalgebra::SMatrix;

/// Rows of a product: the increments of the six moving states, then the event quantity q and
/// its rate q' at the end and at the start of the step (an even number: whole SSE2 vectors).
pub const ROWS: usize = 10;
/// Moving states (all but ONE): the columns multiplied by x.
pub const MOVING: usize = 6;
pub const Q_END: usize = 6;
pub const QDOT_END: usize = 7;
pub const Q_START: usize = 8;
pub const QDOT_START: usize = 9;

const _: () = assert!(ONE == MOVING && N == MOVING + 1);

/// One step's increments and event quantities: `x(h) − x(0)` in rows `..MOVING`.
pub type Product<T, const R: usize = ROWS> = [T; R];

/// A product's result, on x86-64 aligned like the 256-bit stores that write it: an unaligned
/// store may straddle cache lines, and a load that spans two stores waits for both to retire
/// instead of being forwarded (measured: a run's screen about 1.5× slower). Elsewhere the
/// alignment would only pad the stack frames (the firmware's budget).
#[derive(Clone, Copy, Debug)]
#[cfg_attr(target_arch = "x86_64", repr(C, align(32)))]
#[cfg_attr(not(target_arch = "x86_64"), repr(C))]
pub struct Rows<T, const R: usize>(pub [T; R]);

impl<T, const R: usize> core::ops::Deref for Rows<T, R> {
    type Target = [T; R];
    fn deref(&self) -> &[T; R] {
        &self.0
    }
}

/// The step matrices of one internal step h (or, with `R` rows, of a run of them: see the
/// sweep's tables).
///
/// The event quantity of the sliding modes is the friction DOF's relative velocity v_j (m/s)
/// and its rate (m/s²), without the slip direction σ (the caller applies it); of the stuck
/// mode the friction force needed to stay stuck f_req (N) and its rate (N/s).
#[derive(Clone, Debug)]
// Aligned so that every f64 column (80 bytes) is too: SSE2 folds only aligned loads.
#[repr(C, align(16))]
pub struct StepMatrices<T, const R: usize = ROWS> {
    /// Columns of the free/sliding family (sliding adds σF·`unit` to the constant column),
    /// then of the stuck mode.
    cols: [[Product<T, R>; MOVING]; 2],
    /// Constant column per newton of friction resisting positive slip.
    unit: Product<T, R>,
    /// Constant columns of Free, SlipPos, SlipNeg and Stick (in `Mode`'s order) at the current F.
    konst: [Product<T, R>; 4],
}

/// Writes the step product's columns for the flow increment `e` = Φ − I (f64, 7×7; its constant
/// column read as zero unless `with_konst`) and the event rows q = `lq`·x, q' = `ld`·x: the
/// moving states' columns into `cols`, the constant one into `konst`. Column by column, so
/// that no f64 copy of the whole is made (the firmware's stack).
fn write_columns<T: Real>(
    e: &SMatrix<f64, N, N>,
    with_konst: bool,
    (lq, ld): (&[f64; N], &[f64; N]),
    cols: &mut [Product<T>; MOVING],
    konst: &mut Product<T>,
) {
    for j in 0..N {
        let e_ij = |i: usize| if j == ONE && !with_konst { 0.0 } else { e[(i, j)] };
        let mut col = [0.0; ROWS];
        for (i, c) in col.iter_mut().enumerate().take(MOVING) {
            *c = e_ij(i);
        }
        // ℓ·x(h) = ℓ·(I + E)·x; row ONE of E is zero, so ℓ[ONE] passes through unchanged.
        let at_end = |l: &[f64; N]| l[j] + (0..MOVING).map(|i| l[i] * e_ij(i)).sum::<f64>();
        col[Q_END] = at_end(lq);
        col[QDOT_END] = at_end(ld);
        col[Q_START] = lq[j];
        col[QDOT_START] = ld[j];
        *cols.get_mut(j).unwrap_or(konst) = col.map(T::of);
    }
}

impl<T: Real, const R: usize> StepMatrices<T, R> {
    /// All zero: advances nothing (storage for a model before its first configuration).
    pub const ZERO: Self = StepMatrices {
        cols: [[[T::ZERO; R]; MOVING]; 2],
        unit: [T::ZERO; R],
        konst: [[T::ZERO; R]; 4],
    };

    /// Sets a family's columns from `col(j)`, the product's column for state j; j = ONE: the
    /// constant column of the family's base mode (Free or Stick). Sliding adds
    /// σF·[`Self::set_unit`]'s column to Free's.
    #[cfg(feature = "sweep")]
    pub fn set_columns(&mut self, family: Family, col: impl Fn(usize) -> [f64; R]) {
        for (j, c) in self.cols[family.index()].iter_mut().enumerate() {
            *c = col(j).map(T::of);
        }
        self.konst[family.base_mode().index()] = col(ONE).map(T::of);
    }

    /// Sets the constant column per newton of friction resisting positive slip.
    #[cfg(feature = "sweep")]
    pub fn set_unit(&mut self, unit: &[f64; R]) {
        self.unit = unit.map(T::of);
    }

    /// Sets the sliding modes' constant columns for the kinetic friction `f` (N).
    pub fn set_friction(&mut self, f: T) {
        let free = Mode::Free.index();
        for (mode, force) in [(Mode::SlipPos, f), (Mode::SlipNeg, -f)] {
            self.konst[mode.index()] = core::array::from_fn(|i| self.konst[free][i] + force * self.unit[i]);
        }
    }

    /// The flow's increment Φ − I over the step of the stuck mode or, with a unit friction
    /// force resisting positive slip in its constant column, of the sliding family; from the
    /// product's columns, in f64.
    #[cfg(feature = "sweep")]
    pub fn increment(&self, family: Family) -> SMatrix<f64, N, N> {
        let konst = match family {
            Family::Stick => &self.konst[Mode::Stick.index()],
            Family::Slip => &self.unit,
        };
        SMatrix::from_fn(|i, j| match (i < MOVING, j < MOVING) {
            (false, _) => 0.0,
            (true, true) => self.cols[family.index()][j][i].as_f64(),
            (true, false) => konst[i].as_f64(),
        })
    }

    /// The step product of `mode` at state `x`: by 256-bit vectors where the CPU has AVX,
    /// else by SSE2's 128-bit ones. Both do the same IEEE multiplies and adds in the same order
    /// (no fused multiply–add), so the results are identical bit for bit.
    #[inline]
    pub fn product(&self, mode: Mode, x: &[T; N]) -> Rows<T, R> {
        #[cfg(target_arch = "x86_64")]
        if avx::available() {
            // SAFETY: CPUID and XGETBV say the CPU and the OS support AVX.
            return unsafe { self.product_avx(mode, x) };
        }
        self.product_portable(mode, x)
    }

    /// Out of line: inlined, the compiler drops the padding rows and then vectorizes only part
    /// of the rest (measured: more instructions).
    #[inline(never)]
    fn product_portable(&self, mode: Mode, x: &[T; N]) -> Rows<T, R> {
        self.product_body(mode, x)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    #[inline(never)]
    unsafe fn product_avx(&self, mode: Mode, x: &[T; N]) -> Rows<T, R> {
        self.product_body(mode, x)
    }

    #[inline(always)]
    fn product_body(&self, mode: Mode, x: &[T; N]) -> Rows<T, R> {
        // Indices, not a choice of references: the compiler then knows every column is aligned.
        let cols = &self.cols[mode.family().index()];
        let konst = &self.konst[mode.index()];
        let mut y = Rows(*konst);
        for (col, &xj) in cols.iter().zip(x.iter()) {
            for (yi, &c) in y.0.iter_mut().zip(col.iter()) {
                *yi += c * xj;
            }
        }
        y
    }
}

impl<T: Real> StepMatrices<T> {
    /// Sets the stuck mode from its increment `e` and the rows of f_req and its rate.
    pub fn set_stick(&mut self, e: &SMatrix<f64, N, N>, r: &[f64; N], r_dot: &[f64; N]) {
        let [.., stick] = &mut self.konst;
        write_columns(e, true, (r, r_dot), &mut self.cols[Family::Stick.index()], stick);
    }

    /// Sets the sliding family from the free increment `e_unit` (Φ − I of the free system with a
    /// unit friction force in its constant column), the friction DOF's velocity index `fv`, the
    /// free system's row `a_fv` of that velocity, and its mass `fm` (kg).
    pub fn set_slip(&mut self, e_unit: &SMatrix<f64, N, N>, fv: usize, a_fv: &[f64; N], fm: f64) {
        let mut lq = [0.0; N];
        lq[fv] = 1.0;
        let [free, ..] = &mut self.konst;
        write_columns(e_unit, false, (&lq, a_fv), &mut self.cols[Family::Slip.index()], free);
        // Per newton: the increments gain Φ's friction column u, and q' = a_fv·x − σF/m at both ends.
        let u = e_unit.column(ONE);
        let mut unit = [0.0; ROWS];
        for i in 0..MOVING {
            unit[i] = u[i];
        }
        unit[Q_END] = u[fv];
        unit[QDOT_END] = (0..MOVING).map(|i| a_fv[i] * u[i]).sum::<f64>() - 1.0 / fm;
        unit[QDOT_START] = -1.0 / fm;
        self.unit = unit.map(T::of);
    }
}

/// Run-time detection of AVX (the core is `no_std`: no `is_x86_feature_detected!`).
/// Read once; a relaxed atomic suffices since every thread computes the same answer.
#[cfg(target_arch = "x86_64")]
mod avx {
    use core::sync::atomic::{AtomicU8, Ordering::Relaxed};

    /// 0 not yet known, 1 absent, 2 present.
    static STATE: AtomicU8 = AtomicU8::new(0);

    #[inline]
    pub fn available() -> bool {
        match STATE.load(Relaxed) {
            2 => true,
            1 => false,
            _ => {
                let yes = detect();
                STATE.store(1 + yes as u8, Relaxed);
                yes
            }
        }
    }

    /// CPUID.1:ECX has AVX and OSXSAVE, and XCR0 says the OS saves the XMM and YMM registers.
    #[cold]
    fn detect() -> bool {
        const OSXSAVE_AND_AVX: u32 = (1 << 27) | (1 << 28);
        let leaf1 = core::arch::x86_64::__cpuid(1);
        // SAFETY: OSXSAVE set means the OS enabled XGETBV.
        leaf1.ecx & OSXSAVE_AND_AVX == OSXSAVE_AND_AVX && unsafe { xcr0() } & 0b110 == 0b110
    }

    #[target_feature(enable = "xsave")]
    unsafe fn xcr0() -> u64 {
        core::arch::x86_64::_xgetbv(0)
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::{Params, Simulator};

    /// The AVX and the SSE2 product agree bit for bit over whole runs (if this CPU has AVX).
    #[test]
    fn avx_product_equals_the_portable_one() {
        if !avx::available() {
            return;
        }
        let mut p = Params::default();
        p.set("F", 0.5).unwrap();
        let tp = p.effective_pulse_duration();
        let mut sim = Simulator::<f64>::new(&p, tp / 300.0).unwrap();
        for _ in 0..2000 {
            sim.step().unwrap();
            let x = sim.state().x;
            let steps = &sim.tables.steps;
            for mode in Mode::ALL {
                // SAFETY: AVX is available (checked above).
                let fast = unsafe { steps.product_avx(mode, &x) };
                assert_eq!(
                    fast.0.map(f64::to_bits),
                    steps.product_portable(mode, &x).0.map(f64::to_bits)
                );
            }
        }
    }
}
