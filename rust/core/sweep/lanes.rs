//! Lane-wise arithmetic and the CPU dispatch of the stepped paths.
//!
//! The stepped kernel ([`crate::sweep::stepped`]) and the stage road
//! ([`crate::sweep::stage_road`]) hold every quantity of `L` realisations as
//! `[f64; L]` and write their loops with the lanes innermost, so each line
//! compiles to one vector instruction. Their bodies are generic over how a
//! product and a sum combine ([`MulAdd`]): [`Fused`] (`a·b + c` rounded once,
//! one instruction on CPUs with FMA) or [`Plain`] (rounded twice). Their entry
//! points run the body compiled for AVX + FMA with Fused when
//! [`fused_available`], else the baseline body with Plain. Each lane performs exactly the operations a lone realisation
//! would, so on a given CPU a realisation's figures do not depend on its lane,
//! its group or the thread count; across CPUs with and without FMA they
//! differ by round-off.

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
