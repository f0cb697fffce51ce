//! Lane-wise arithmetic and the CPU dispatch of the stepped paths.
//!
//! The stepped kernel ([`crate::sweep::lane::kernel`]) and the stage road
//! ([`crate::sweep::lane::stage_road`]) advance `L` realisations together. The
//! stage road holds every quantity as `[f64; L]` with the lanes innermost, so
//! each line compiles to one vector instruction; the kernel's step holds its
//! state in a lane vector ([`Lanes`]): [`Arr`] (`[f64; L]`, lane loops the
//! compiler vectorises) or, on x86-64 with AVX + FMA, [`Avx8`] (eight lanes in
//! two 256-bit registers, written with the CPU's instructions: two independent
//! chains per operation; the compiler's own vectorisation of eight-lane arrays
//! spills and shuffles registers, several times slower). Both
//! perform the same operations in the same order, so they give the same bits
//! (a test compares).
//!
//! How a product and a sum combine ([`MulAdd`]): [`Fused`] (`a·b + c` rounded
//! once, one instruction on CPUs with FMA) or [`Plain`] (rounded twice). The
//! entry points run the body compiled for AVX + FMA with Fused when
//! [`fused_available`], else the baseline body with Plain. Each lane performs
//! exactly the operations a lone realisation would, so on a given CPU a
//! realisation's figures do not depend on its lane, its group or the thread
//! count; across CPUs with and without FMA they differ by round-off.
//!
//! The tyre law is written once over [`TireArith`] (the general loop runs it on
//! `f64`); the lane vectors implement it, and [`Lanes`] extends it.

pub use crate::model::tire::TireArith;

/// How a product and a sum combine.
pub trait MulAdd: Copy {
    /// `a · b + c`.
    fn mul_add(a: f64, b: f64, c: f64) -> f64;
}

/// `a · b + c` rounded once (hardware FMA where the dispatch picks it).
#[derive(Debug, Clone, Copy)]
pub struct Fused;

/// `a · b + c` rounded twice.
#[derive(Debug, Clone, Copy)]
pub struct Plain;

impl MulAdd for Fused {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

impl MulAdd for Plain {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// Whether this CPU runs the fused, 256-bit variant.
#[must_use]
pub fn fused_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `L` lanes of f64 and the operations the stepped kernel's step uses. The
/// semantics are lane-wise and exact as named (one rounding per operation,
/// [`TireArith::mul_add`] rounding as [`Lanes::Round`]).
pub trait Lanes<const L: usize>: TireArith {
    /// How [`TireArith::mul_add`] rounds (and the stage road with it).
    type Round: MulAdd;
    /// The lanes of `a`.
    fn load(a: &[f64; L]) -> Self;
    /// Write the lanes to `a`.
    fn store(self, a: &mut [f64; L]);
    /// `self + b`.
    fn add(self, b: Self) -> Self;
    /// `self − b`.
    fn sub(self, b: Self) -> Self;
    /// Whether some lane is infinite or NaN.
    fn any_non_finite(self) -> bool;
    /// The larger of `self` and `b` (as `f64::max` where neither is NaN).
    fn max(self, b: Self) -> Self;
    /// The smaller of `self` and `b` (as `f64::min` where neither is NaN).
    fn min(self, b: Self) -> Self;
    /// 1 where `self <= 0`, else 0 (NaN: 0).
    fn ones_where_nonpositive(self) -> Self;
}

/// `[f64; L]` with lane loops, rounding as `M`.
#[derive(Debug, Clone, Copy)]
pub struct Arr<M, const L: usize>(pub [f64; L], std::marker::PhantomData<M>);

impl<M: MulAdd, const L: usize> Arr<M, L> {
    #[inline(always)]
    fn map(f: impl FnMut(usize) -> f64) -> Self {
        Self(std::array::from_fn(f), std::marker::PhantomData)
    }
}

impl<M: MulAdd, const L: usize> Lanes<L> for Arr<M, L> {
    type Round = M;
    #[inline(always)]
    fn load(a: &[f64; L]) -> Self {
        Self(*a, std::marker::PhantomData)
    }
    #[inline(always)]
    fn store(self, a: &mut [f64; L]) {
        *a = self.0;
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        Self::map(|l| self.0[l] + b.0[l])
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        Self::map(|l| self.0[l] - b.0[l])
    }
    #[inline(always)]
    fn any_non_finite(self) -> bool {
        self.0.iter().any(|x| !x.is_finite())
    }
    #[inline(always)]
    fn max(self, b: Self) -> Self {
        Self::map(|l| self.0[l].max(b.0[l]))
    }
    #[inline(always)]
    fn min(self, b: Self) -> Self {
        Self::map(|l| self.0[l].min(b.0[l]))
    }
    #[inline(always)]
    fn ones_where_nonpositive(self) -> Self {
        Self::map(|l| if self.0[l] <= 0.0 { 1.0 } else { 0.0 })
    }
}

impl<M: MulAdd, const L: usize> TireArith for Arr<M, L> {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self([x; L], std::marker::PhantomData)
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        Self::map(|l| self.0[l] * b.0[l])
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        Self::map(|l| M::mul_add(self.0[l], b.0[l], c.0[l]))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Self::map(|l| self.0[l].abs())
    }
    #[inline(always)]
    fn push_only(f: Self, d: Self) -> Self {
        Self::map(|l| if d.0[l] > 0.0 && f.0[l] > 0.0 { f.0[l] } else { 0.0 })
    }
}

/// Eight lanes in two 256-bit registers, fused multiply-add: two independent
/// dependency chains per operation, which a core that issues several vector
/// operations a cycle overlaps (the step's chain is long, its width small).
///
/// Values of this type are made only inside functions compiled for AVX + FMA
/// and entered after [`fused_available`] (the stepped kernel's `run_fused`),
/// which is what makes its instructions sound to execute.
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub struct Avx8(std::arch::x86_64::__m256d, std::arch::x86_64::__m256d);

#[cfg(target_arch = "x86_64")]
macro_rules! both {
    ($f:ident, $($a:expr),+) => {
        // SAFETY: AVX and FMA are present whenever an Avx8 exists (the type's contract).
        unsafe { Self(std::arch::x86_64::$f($($a.0),+), std::arch::x86_64::$f($($a.1),+)) }
    };
}

#[cfg(target_arch = "x86_64")]
impl Lanes<8> for Avx8 {
    type Round = Fused;
    #[inline(always)]
    fn load(a: &[f64; 8]) -> Self {
        // SAFETY: the type's contract; unaligned accesses to lanes 0..4 and 4..8 of eight.
        unsafe { Self(std::arch::x86_64::_mm256_loadu_pd(a.as_ptr()), std::arch::x86_64::_mm256_loadu_pd(a.as_ptr().add(4))) }
    }
    #[inline(always)]
    fn store(self, a: &mut [f64; 8]) {
        // SAFETY: the type's contract; unaligned accesses to lanes 0..4 and 4..8 of eight.
        unsafe {
            std::arch::x86_64::_mm256_storeu_pd(a.as_mut_ptr(), self.0);
            std::arch::x86_64::_mm256_storeu_pd(a.as_mut_ptr().add(4), self.1);
        }
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        both!(_mm256_add_pd, self, b)
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        both!(_mm256_sub_pd, self, b)
    }
    #[inline(always)]
    fn any_non_finite(self) -> bool {
        use std::arch::x86_64::{_mm256_cmp_pd, _mm256_movemask_pd, _mm256_or_pd, _mm256_set1_pd, _CMP_NLT_UQ};
        let a = self.abs();
        // SAFETY: AVX and FMA are present whenever an Avx8 exists (the type's contract).
        unsafe {
            let inf = _mm256_set1_pd(f64::INFINITY);
            _mm256_movemask_pd(_mm256_or_pd(_mm256_cmp_pd::<_CMP_NLT_UQ>(a.0, inf), _mm256_cmp_pd::<_CMP_NLT_UQ>(a.1, inf))) != 0
        }
    }
    #[inline(always)]
    fn max(self, b: Self) -> Self {
        both!(_mm256_max_pd, self, b)
    }
    #[inline(always)]
    fn min(self, b: Self) -> Self {
        both!(_mm256_min_pd, self, b)
    }
    #[inline(always)]
    fn ones_where_nonpositive(self) -> Self {
        use std::arch::x86_64::{_mm256_and_pd, _mm256_cmp_pd, _mm256_set1_pd, _mm256_setzero_pd, _CMP_LE_OQ};
        // SAFETY: AVX and FMA are present whenever an Avx8 exists (the type's contract).
        unsafe {
            let (zero, one) = (_mm256_setzero_pd(), _mm256_set1_pd(1.0));
            Self(
                _mm256_and_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(self.0, zero), one),
                _mm256_and_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(self.1, zero), one),
            )
        }
    }
}

#[cfg(target_arch = "x86_64")]
impl TireArith for Avx8 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: AVX and FMA are present whenever an Avx8 exists (the type's contract).
        unsafe {
            let v = std::arch::x86_64::_mm256_set1_pd(x);
            Self(v, v)
        }
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        both!(_mm256_mul_pd, self, b)
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        both!(_mm256_fmadd_pd, self, b, c)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let m = Self::splat(-0.0);
        both!(_mm256_andnot_pd, m, self)
    }
    #[inline(always)]
    fn push_only(f: Self, d: Self) -> Self {
        use std::arch::x86_64::{_mm256_and_pd, _mm256_cmp_pd, _mm256_max_pd, _mm256_setzero_pd, _CMP_GT_OQ};
        // SAFETY: AVX and FMA are present whenever an Avx8 exists (the type's contract).
        unsafe {
            let zero = _mm256_setzero_pd();
            Self(
                _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(d.0, zero), _mm256_max_pd(f.0, zero)),
                _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(d.1, zero), _mm256_max_pd(f.1, zero)),
            )
        }
    }
}
