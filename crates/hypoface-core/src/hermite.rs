//! Cubic Hermite segments and the piecewise boundary curve of the paper's eq. 2.

use crate::Lin;

/// The four cubic Hermite basis functions at `t` ∈ [0, 1]: H0 = 2t³−3t²+1, H1 = −2t³+3t², H2 = t³−2t²+t, H3 = t³−t².
#[inline]
pub fn hermite_basis(t: f32) -> [f32; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    [
        2.0 * t3 - 3.0 * t2 + 1.0,
        -2.0 * t3 + 3.0 * t2,
        t3 - 2.0 * t2 + t,
        t3 - t2,
    ]
}

/// Derivatives of [`hermite_basis`] with respect to `t`.
#[inline]
pub fn hermite_basis_derivative(t: f32) -> [f32; 4] {
    let t2 = t * t;
    [
        6.0 * t2 - 6.0 * t,
        -6.0 * t2 + 6.0 * t,
        3.0 * t2 - 4.0 * t + 1.0,
        3.0 * t2 - 2.0 * t,
    ]
}

/// One cubic Hermite segment Cᵢ(t) = Pᵢ·H0 + Pᵢ₊₁·H1 + Tᵢ·H2 + Tᵢ₊₁·H3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HermiteSegment<T> {
    /// Start point Pᵢ.
    pub p0: T,
    /// End point Pᵢ₊₁.
    pub p1: T,
    /// Tangent at the start, in units of the segment parameter t.
    pub t0: T,
    /// Tangent at the end.
    pub t1: T,
}

impl<T: Lin> HermiteSegment<T> {
    /// The segment as power-basis coefficients `[d, c, b, a]` of a·t³ + b·t² + c·t + d, for Horner evaluation.
    #[inline]
    pub fn power_coefficients(&self) -> [T; 4] {
        let (p0, p1, t0, t1) = (self.p0, self.p1, self.t0, self.t1);
        let d = p0;
        let c = t0;
        let b = (p1 - p0) * 3.0 - t0 * 2.0 - t1;
        let a = (p0 - p1) * 2.0 + t0 + t1;
        [d, c, b, a]
    }

    /// The point at `t`.
    #[inline]
    pub fn eval(&self, t: f32) -> T {
        let h = hermite_basis(t);
        self.p0 * h[0] + self.p1 * h[1] + self.t0 * h[2] + self.t1 * h[3]
    }

    /// dC/dt at `t`.
    #[inline]
    pub fn derivative(&self, t: f32) -> T {
        let h = hermite_basis_derivative(t);
        self.p0 * h[0] + self.p1 * h[1] + self.t0 * h[2] + self.t1 * h[3]
    }
}

/// Where parameter `u` ∈ \[0, 1\] falls on a curve of `n` uniform segments (eq. 2): the segment index and local t.
/// `u` is clamped to [0, 1]; u = 1 falls at the end of the last segment.
#[inline]
pub fn locate_segment(n: usize, u: f32) -> (usize, f32) {
    if n == 0 {
        return (0, 0.0);
    }
    let s = u.clamp(0.0, 1.0) * n as f32;
    // `as usize` saturates; the min keeps u = 1 in the last segment.
    let i = (s as usize).min(n - 1);
    (i, s - i as f32)
}

/// Catmull–Rom tangents with tension `tension` along a chain of points `p` with optional neighbours before the first
/// and after the last point: Tᵢ = τ·(Pᵢ₊₁ − Pᵢ₋₁)/2, one-sided Tᵢ = τ·(Pᵢ₊₁ − Pᵢ) at an open end.
pub fn catmull_rom_tangents<T: Lin>(p: &[T], before: Option<T>, after: Option<T>, tension: f32, out: &mut Vec<T>) {
    out.clear();
    let n = p.len();
    if n == 0 {
        return;
    }
    if n == 1 {
        out.push(p[0] * 0.0);
        return;
    }
    for i in 0..n {
        let prev = if i > 0 { Some(p[i - 1]) } else { before };
        let next = if i + 1 < n { Some(p[i + 1]) } else { after };
        let t = match (prev, next) {
            (Some(a), Some(b)) => (b - a) * (0.5 * tension),
            (None, Some(b)) => (b - p[i]) * tension,
            (Some(a), None) => (p[i] - a) * tension,
            (None, None) => p[i] * 0.0,
        };
        out.push(t);
    }
}

/// The piecewise Hermite boundary curve C(u) of eq. 2, through `points` (n + 1 of them) with `tangents`.
/// n = 0 is the constant curve C(u) = P0.
#[derive(Clone, Copy, Debug)]
pub struct BoundaryCurve<'a, T> {
    /// The n + 1 feature points.
    pub points: &'a [T],
    /// One tangent per point, in segment-parameter units.
    pub tangents: &'a [T],
}

impl<T: Lin> BoundaryCurve<'_, T> {
    fn segment(&self, i: usize) -> HermiteSegment<T> {
        HermiteSegment {
            p0: self.points[i],
            p1: self.points[i + 1],
            t0: self.tangents[i],
            t1: self.tangents[i + 1],
        }
    }

    /// C(u).
    pub fn eval(&self, u: f32) -> T {
        let n = self.points.len().saturating_sub(1);
        if n == 0 {
            return self.points[0];
        }
        let (i, t) = locate_segment(n, u);
        self.segment(i).eval(t)
    }

    /// dC/du = n·dCᵢ/dt.
    pub fn derivative(&self, u: f32) -> T {
        let n = self.points.len().saturating_sub(1);
        if n == 0 {
            return self.points[0] * 0.0;
        }
        let (i, t) = locate_segment(n, u);
        self.segment(i).derivative(t) * n as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn basis_is_a_partition_of_unity_with_the_right_ends() {
        for k in 0..=10 {
            let t = k as f32 / 10.0;
            let h = hermite_basis(t);
            assert!((h[0] + h[1] - 1.0).abs() < 1e-6);
        }
        assert_eq!(hermite_basis(0.0), [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(hermite_basis(1.0), [0.0, 1.0, 0.0, 0.0]);
        assert_eq!(hermite_basis_derivative(0.0), [0.0, 0.0, 1.0, 0.0]);
        assert_eq!(hermite_basis_derivative(1.0), [0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn segment_hits_endpoints_and_end_tangents() {
        let s = HermiteSegment {
            p0: Vec3::new(1.0, 2.0, 3.0),
            p1: Vec3::new(-2.0, 0.5, 4.0),
            t0: Vec3::new(0.3, -1.0, 2.0),
            t1: Vec3::new(1.5, 0.0, -0.7),
        };
        assert_eq!(s.eval(0.0), s.p0);
        assert_eq!(s.eval(1.0), s.p1);
        assert!((s.derivative(0.0) - s.t0).length() < 1e-6);
        assert!((s.derivative(1.0) - s.t1).length() < 1e-6);
        let c = s.power_coefficients();
        for k in 0..=8 {
            let t = k as f32 / 8.0;
            let horner = ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
            assert!((horner - s.eval(t)).length() < 1e-5);
        }
    }

    #[test]
    fn curve_passes_through_every_point_at_i_over_n() {
        let pts: Vec<Vec3> = (0..5)
            .map(|i| Vec3::new(i as f32, (i as f32 * 1.3).sin(), 0.2 * i as f32 * i as f32))
            .collect();
        let mut tan = Vec::new();
        catmull_rom_tangents(&pts, None, None, 1.0, &mut tan);
        let c = BoundaryCurve {
            points: &pts,
            tangents: &tan,
        };
        let n = pts.len() - 1;
        for (i, p) in pts.iter().enumerate() {
            assert!((c.eval(i as f32 / n as f32) - *p).length() < 1e-6, "point {i}");
        }
        // The derivative in u is continuous at the interior knots (C¹).
        for i in 1..n {
            let u = i as f32 / n as f32;
            let left = c.derivative(u - 1e-4);
            let right = c.derivative(u + 1e-4);
            assert!((left - right).length() < 1e-2, "knot {i}: {left} vs {right}");
        }
    }

    #[test]
    fn n_zero_is_constant() {
        let p = [Vec3::new(1.0, 2.0, 3.0)];
        let mut tan = Vec::new();
        catmull_rom_tangents(&p, None, None, 1.0, &mut tan);
        let c = BoundaryCurve {
            points: &p,
            tangents: &tan,
        };
        for u in [0.0, 0.3, 1.0] {
            assert_eq!(c.eval(u), p[0]);
            assert_eq!(c.derivative(u), Vec3::ZERO);
        }
    }

    #[test]
    fn two_point_curve_without_neighbours_is_a_straight_line() {
        let p = [Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0)];
        let mut tan = Vec::new();
        catmull_rom_tangents(&p, None, None, 1.0, &mut tan);
        let c = BoundaryCurve {
            points: &p,
            tangents: &tan,
        };
        for k in 0..=10 {
            let u = k as f32 / 10.0;
            assert!((c.eval(u) - Vec3::new(2.0 * u, 0.0, 0.0)).length() < 1e-6);
        }
    }

    #[test]
    fn locate_segment_clamps() {
        assert_eq!(locate_segment(3, 1.0), (2, 1.0));
        assert_eq!(locate_segment(3, -1.0), (0, 0.0));
        assert_eq!(locate_segment(3, f32::NAN).0, 0);
        assert_eq!(locate_segment(0, 0.5), (0, 0.0));
    }
}
