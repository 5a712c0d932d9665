//! The bilinearly blended Coons patch of the paper's eq. 1.

use glam::Vec3;

use crate::Lin;
use crate::hermite::BoundaryCurve;

/// A curve parameterised over [0, 1] with a derivative.
pub trait Curve<T> {
    /// The point at `u`.
    fn eval(&self, u: f32) -> T;
    /// d/du at `u`.
    fn derivative(&self, u: f32) -> T;
}

impl<T: Lin> Curve<T> for BoundaryCurve<'_, T> {
    fn eval(&self, u: f32) -> T {
        BoundaryCurve::eval(self, u)
    }
    fn derivative(&self, u: f32) -> T {
        BoundaryCurve::derivative(self, u)
    }
}

/// A curve traversed backwards: `Reversed(c).eval(u) == c.eval(1 − u)`. Lets two patches share one curve object.
#[derive(Clone, Copy, Debug)]
pub struct Reversed<C>(pub C);

impl<T: Lin, C: Curve<T>> Curve<T> for Reversed<C> {
    fn eval(&self, u: f32) -> T {
        self.0.eval(1.0 - u)
    }
    fn derivative(&self, u: f32) -> T {
        self.0.derivative(1.0 - u) * -1.0
    }
}

/// A Coons patch with the paper's naming: B1(u) along v = 0 from P10 to P20, B3(u) along v = 1 from P40 to P30,
/// B2(v) along u = 0 from P10 to P40, B4(v) along u = 1 from P20 to P30.
///
/// H(u,v) = (1−u)·B2(v) + u·B4(v) + (1−v)·B1(u) + v·B3(u) − [(1−u)(1−v)·P10 + u(1−v)·P20 + u·v·P30 + (1−u)·v·P40].
/// The corners are taken from the curves' ends (B1(0) = P10, B1(1) = P20, B3(1) = P30, B3(0) = P40).
#[derive(Clone, Copy, Debug)]
pub struct CoonsPatch<C1, C2, C3, C4> {
    /// Boundary along v = 0.
    pub b1: C1,
    /// Boundary along u = 0.
    pub b2: C2,
    /// Boundary along v = 1.
    pub b3: C3,
    /// Boundary along u = 1.
    pub b4: C4,
}

/// A point on a patch with its partial derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// H(u, v).
    pub position: Vec3,
    /// ∂H/∂u.
    pub du: Vec3,
    /// ∂H/∂v.
    pub dv: Vec3,
}

impl SurfacePoint {
    /// The unit normal Hu × Hv (zero where the patch is degenerate).
    pub fn normal(&self) -> Vec3 {
        self.du.cross(self.dv).normalize_or_zero()
    }
}

impl<C1, C2, C3, C4> CoonsPatch<C1, C2, C3, C4> {
    /// The corners [P10, P20, P30, P40].
    pub fn corners<T: Lin>(&self) -> [T; 4]
    where
        C1: Curve<T>,
        C3: Curve<T>,
    {
        [
            self.b1.eval(0.0),
            self.b1.eval(1.0),
            self.b3.eval(1.0),
            self.b3.eval(0.0),
        ]
    }

    /// H(u, v) (eq. 1).
    pub fn eval<T: Lin>(&self, u: f32, v: f32) -> T
    where
        C1: Curve<T>,
        C2: Curve<T>,
        C3: Curve<T>,
        C4: Curve<T>,
    {
        let [p10, p20, p30, p40] = self.corners();
        let (iu, iv) = (1.0 - u, 1.0 - v);
        self.b2.eval(v) * iu + self.b4.eval(v) * u + self.b1.eval(u) * iv + self.b3.eval(u) * v
            - (p10 * (iu * iv) + p20 * (u * iv) + p30 * (u * v) + p40 * (iu * v))
    }

    /// (H, ∂H/∂u, ∂H/∂v) at (u, v).
    pub fn eval_with_derivatives<T: Lin>(&self, u: f32, v: f32) -> (T, T, T)
    where
        C1: Curve<T>,
        C2: Curve<T>,
        C3: Curve<T>,
        C4: Curve<T>,
    {
        let [p10, p20, p30, p40] = self.corners();
        let (iu, iv) = (1.0 - u, 1.0 - v);
        let (b1, b2, b3, b4) = (self.b1.eval(u), self.b2.eval(v), self.b3.eval(u), self.b4.eval(v));
        let h =
            b2 * iu + b4 * u + b1 * iv + b3 * v - (p10 * (iu * iv) + p20 * (u * iv) + p30 * (u * v) + p40 * (iu * v));
        let hu =
            b4 - b2 + self.b1.derivative(u) * iv + self.b3.derivative(u) * v - ((p20 - p10) * iv + (p30 - p40) * v);
        let hv =
            self.b2.derivative(v) * iu + self.b4.derivative(v) * u + b3 - b1 - ((p40 - p10) * iu + (p30 - p20) * u);
        (h, hu, hv)
    }
}

impl<C1: Curve<Vec3>, C2: Curve<Vec3>, C3: Curve<Vec3>, C4: Curve<Vec3>> CoonsPatch<C1, C2, C3, C4> {
    /// Position, derivatives and normal at (u, v).
    pub fn surface_point(&self, u: f32, v: f32) -> SurfacePoint {
        let (position, du, dv) = self.eval_with_derivatives(u, v);
        SurfacePoint { position, du, dv }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hermite::catmull_rom_tangents;

    fn owned(points: Vec<Vec3>) -> (Vec<Vec3>, Vec<Vec3>) {
        let mut t = Vec::new();
        catmull_rom_tangents(&points, None, None, 1.0, &mut t);
        (points, t)
    }

    #[test]
    fn bilinear_patch_is_reproduced_exactly() {
        // Straight boundaries: the Coons patch is the bilinear patch through the corners.
        let p10 = Vec3::new(0.0, 0.0, 0.0);
        let p20 = Vec3::new(2.0, 0.1, 0.3);
        let p30 = Vec3::new(2.2, 1.9, -0.4);
        let p40 = Vec3::new(-0.1, 2.0, 0.5);
        let c1 = owned(vec![p10, p20]);
        let c3 = owned(vec![p40, p30]);
        let c2 = owned(vec![p10, p40]);
        let c4 = owned(vec![p20, p30]);
        let patch = CoonsPatch {
            b1: BoundaryCurve {
                points: &c1.0,
                tangents: &c1.1,
            },
            b2: BoundaryCurve {
                points: &c2.0,
                tangents: &c2.1,
            },
            b3: BoundaryCurve {
                points: &c3.0,
                tangents: &c3.1,
            },
            b4: BoundaryCurve {
                points: &c4.0,
                tangents: &c4.1,
            },
        };
        for i in 0..=6 {
            for j in 0..=6 {
                let (u, v) = (i as f32 / 6.0, j as f32 / 6.0);
                let bilinear = p10 * (1.0 - u) * (1.0 - v) + p20 * u * (1.0 - v) + p30 * u * v + p40 * (1.0 - u) * v;
                assert!((patch.eval(u, v) - bilinear).length() < 1e-6);
            }
        }
        // A planar patch has a constant normal.
        let n0 = patch.surface_point(0.5, 0.5).normal();
        assert!(n0.length() > 0.99);
    }

    #[test]
    fn patch_reproduces_its_curved_boundaries_and_derivatives_match_differences() {
        let c1 = owned(vec![Vec3::ZERO, Vec3::new(1.0, -0.2, 0.4), Vec3::new(2.0, 0.0, 0.0)]);
        let c3 = owned(vec![
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(1.0, 2.3, 0.6),
            Vec3::new(2.0, 2.0, 0.0),
        ]);
        let c2 = owned(vec![Vec3::ZERO, Vec3::new(-0.3, 1.0, 0.5), Vec3::new(0.0, 2.0, 0.0)]);
        let c4 = owned(vec![
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.2, 0.7, 0.3),
            Vec3::new(2.1, 1.4, 0.2),
            Vec3::new(2.0, 2.0, 0.0),
        ]);
        let b1 = BoundaryCurve {
            points: &c1.0,
            tangents: &c1.1,
        };
        let b2 = BoundaryCurve {
            points: &c2.0,
            tangents: &c2.1,
        };
        let b3 = BoundaryCurve {
            points: &c3.0,
            tangents: &c3.1,
        };
        let b4 = BoundaryCurve {
            points: &c4.0,
            tangents: &c4.1,
        };
        let patch = CoonsPatch { b1, b2, b3, b4 };
        for k in 0..=20 {
            let s = k as f32 / 20.0;
            assert!((patch.eval(s, 0.0) - b1.eval(s)).length() < 1e-6);
            assert!((patch.eval(s, 1.0) - b3.eval(s)).length() < 1e-6);
            assert!((patch.eval(0.0, s) - b2.eval(s)).length() < 1e-6);
            assert!((patch.eval(1.0, s) - b4.eval(s)).length() < 1e-6);
        }
        let h = 1e-3;
        for (u, v) in [(0.3, 0.4), (0.71, 0.2), (0.55, 0.9)] {
            let sp = patch.surface_point(u, v);
            let du = (patch.eval(u + h, v) - patch.eval(u - h, v)) / (2.0 * h);
            let dv = (patch.eval(u, v + h) - patch.eval(u, v - h)) / (2.0 * h);
            assert!((sp.du - du).length() < 1e-2, "{} vs {}", sp.du, du);
            assert!((sp.dv - dv).length() < 1e-2, "{} vs {}", sp.dv, dv);
        }
    }

    #[test]
    fn reversed_curve_evaluates_backwards() {
        let c = owned(vec![Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::new(3.0, 0.0, 1.0)]);
        let b = BoundaryCurve {
            points: &c.0,
            tangents: &c.1,
        };
        let r = Reversed(b);
        for k in 0..=10 {
            let u = k as f32 / 10.0;
            assert_eq!(Curve::eval(&r, u), b.eval(1.0 - u));
            assert_eq!(Curve::derivative(&r, u), -b.derivative(1.0 - u));
        }
    }
}
