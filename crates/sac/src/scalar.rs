//! The floating-point types the networks are generic over (`f32` for training, `f64` for checks).

use faer::traits::RealField;
use faer::traits::pulp::Arch;

/// A floating-point element type usable by [`crate::Mlp`] and the SAC loss functions.
///
/// Implemented for `f32` (training; uses a vectorized rational `tanh`) and `f64` (gradient checks;
/// uses the standard library `tanh`).
pub trait Scalar:
    RealField
    + Copy
    + Default
    + core::ops::Neg<Output = Self>
    + faer::traits::pulp::bytemuck::Pod
    + Send
    + Sync
    + 'static
{
    /// Converts from `f64` (rounding).
    fn of(x: f64) -> Self;
    /// Converts to `f64` (exact).
    fn to_f64(self) -> f64;
    /// Hyperbolic tangent of every element, in place.
    fn tanh_in_place(xs: &mut [Self]);
    /// Hyperbolic tangent of one value.
    fn tanh(self) -> Self;
    /// Natural exponential.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// `ln(1 + exp(x))`, computed without overflow.
    fn softplus(self) -> Self;
    /// The larger of two values.
    fn max(self, other: Self) -> Self;
    /// The smaller of two values.
    fn min(self, other: Self) -> Self;
}

/// Rational minimax approximation of `tanh` on [-7.9, 7.9] (13/6 odd/even polynomials), written
/// branch-free so that it vectorizes. Absolute error below 5e-7 (about 8 ulp near 1) against `f32::tanh` (tested).
#[inline(always)]
#[allow(clippy::excessive_precision)] // coefficients as published by the fit
fn tanh_rational(x: f32) -> f32 {
    const CLAMP: f32 = 7.905_311;
    const A1: f32 = 4.893_524_6e-3;
    const A3: f32 = 6.372_619_3e-4;
    const A5: f32 = 1.485_722_4e-5;
    const A7: f32 = 5.122_297e-8;
    const A9: f32 = -8.604_671_5e-11;
    const A11: f32 = 2.000_187_9e-13;
    const A13: f32 = -2.760_768_5e-16;
    const B0: f32 = 4.893_525e-3;
    const B2: f32 = 2.268_434_6e-3;
    const B4: f32 = 1.185_347_1e-4;
    const B6: f32 = 1.198_258_4e-6;
    let x = x.clamp(-CLAMP, CLAMP);
    let x2 = x * x;
    let mut p = A13;
    p = p * x2 + A11;
    p = p * x2 + A9;
    p = p * x2 + A7;
    p = p * x2 + A5;
    p = p * x2 + A3;
    p = p * x2 + A1;
    let p = p * x;
    let mut q = B6;
    q = q * x2 + B4;
    q = q * x2 + B2;
    q = q * x2 + B0;
    p / q
}

impl Scalar for f32 {
    #[inline]
    fn of(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    fn tanh_in_place(xs: &mut [Self]) {
        Arch::new().dispatch(
            #[inline(always)]
            || {
                for x in xs.iter_mut() {
                    *x = tanh_rational(*x);
                }
            },
        );
    }
    #[inline]
    fn tanh(self) -> Self {
        tanh_rational(self)
    }
    #[inline]
    fn exp(self) -> Self {
        f32::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        f32::ln(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline]
    fn softplus(self) -> Self {
        if self > 15.0 {
            self
        } else {
            f32::ln_1p(f32::exp(self))
        }
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        f32::max(self, other)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        f32::min(self, other)
    }
}

impl Scalar for f64 {
    #[inline]
    fn of(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    fn tanh_in_place(xs: &mut [Self]) {
        for x in xs.iter_mut() {
            *x = f64::tanh(*x);
        }
    }
    #[inline]
    fn tanh(self) -> Self {
        f64::tanh(self)
    }
    #[inline]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn softplus(self) -> Self {
        if self > 35.0 {
            self
        } else {
            f64::ln_1p(f64::exp(self))
        }
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_tanh_matches_std() {
        let mut worst = 0.0_f64;
        let xs: Vec<f32> = (-200_000..=200_000).map(|i| i as f32 * 1e-4).collect();
        let mut ys = xs.clone();
        f32::tanh_in_place(&mut ys);
        for (x, y) in xs.iter().zip(&ys) {
            worst = worst.max((f64::from(*y) - f64::from(*x).tanh()).abs());
        }
        assert!(worst < 5e-7, "worst abs error {worst}");
        let mut big = [100.0_f32, -100.0, 0.0];
        f32::tanh_in_place(&mut big);
        assert!((big[0] - 1.0).abs() < 1e-6 && (big[1] + 1.0).abs() < 1e-6 && big[2] == 0.0);
    }

    #[test]
    fn softplus_is_stable() {
        assert!((Scalar::softplus(0.0_f64) - 2.0_f64.ln()).abs() < 1e-15);
        assert_eq!(Scalar::softplus(1000.0_f64), 1000.0);
        assert!(Scalar::softplus(-1000.0_f64) >= 0.0);
        assert!((Scalar::softplus(3.0_f32) - 3.048_587_4).abs() < 1e-6);
    }
}
