//! Similarity transforms (scale, rotation, translation) fitted to point pairs: Horn's closed form with unit
//! quaternions (B. K. P. Horn, "Closed-form solution of absolute orientation using unit quaternions", JOSA A 4(4),
//! 1987), the symmetric scale of section 2.D.

use glam::{Mat3, Quat, Vec3};

/// y = scale · rotation · x + translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Similarity {
    pub scale: f32,
    pub rotation: Quat,
    pub translation: Vec3,
}

impl Similarity {
    /// The similarity that changes nothing.
    pub const IDENTITY: Similarity = Similarity {
        scale: 1.0,
        rotation: Quat::IDENTITY,
        translation: Vec3::ZERO,
    };

    pub fn apply(&self, x: Vec3) -> Vec3 {
        self.rotation * x * self.scale + self.translation
    }

    pub fn inverse(&self) -> Similarity {
        let r = self.rotation.inverse();
        Similarity {
            scale: 1.0 / self.scale,
            rotation: r,
            translation: -(r * self.translation) / self.scale,
        }
    }
}

/// The similarity that best maps `src[i]` onto `dst[i]` (weighted least squares); None when fewer than three pairs
/// or all source points coincide.
pub(crate) fn fit_similarity(src: &[Vec3], dst: &[Vec3], weights: &[f32]) -> Option<Similarity> {
    let total: f32 = weights.iter().sum();
    if src.len() < 3 || src.len() != dst.len() || total <= 0.0 {
        return None;
    }
    let cs = src.iter().zip(weights).map(|(p, w)| *p * *w).sum::<Vec3>() / total;
    let cd = dst.iter().zip(weights).map(|(p, w)| *p * *w).sum::<Vec3>() / total;
    let mut m = [[0f64; 3]; 3];
    let (mut ss, mut sd) = (0f64, 0f64);
    for ((a, b), w) in src.iter().zip(dst).zip(weights) {
        let a = (*a - cs).as_dvec3();
        let b = (*b - cd).as_dvec3();
        let w = *w as f64;
        ss += w * a.length_squared();
        sd += w * b.length_squared();
        let (a, b) = (a.to_array(), b.to_array());
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += w * a[i] * b[j];
            }
        }
    }
    if ss <= 1e-12 {
        return None;
    }
    let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = m;
    let n = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let q = largest_eigenvector(n);
    let rotation = Quat::from_xyzw(q[1] as f32, q[2] as f32, q[3] as f32, q[0] as f32).normalize();
    if !rotation.is_finite() {
        return None;
    }
    let scale = (sd / ss).sqrt() as f32;
    if scale.is_nan() || scale <= 0.0 {
        return None;
    }
    Some(Similarity {
        scale,
        rotation,
        translation: cd - rotation * cs * scale,
    })
}

/// The eigenvector of a symmetric 4×4 matrix with the largest eigenvalue (cyclic Jacobi).
fn largest_eigenvector(mut a: [[f64; 4]; 4]) -> [f64; 4] {
    let mut v = [[0f64; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _ in 0..50 {
        let off: f64 = (0..4)
            .flat_map(|i| (0..4).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        if off < 1e-22 {
            break;
        }
        for p in 0..4 {
            for q in p + 1..4 {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in &mut a {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                let (row_p, row_q) = (a[p], a[q]);
                for k in 0..4 {
                    a[p][k] = c * row_p[k] - s * row_q[k];
                    a[q][k] = s * row_p[k] + c * row_q[k];
                }
                for row in &mut v {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = c * vp - s * vq;
                    row[q] = s * vp + c * vq;
                }
            }
        }
    }
    let best = (0..4).max_by(|&i, &j| a[i][i].total_cmp(&a[j][j])).unwrap_or(0);
    [v[0][best], v[1][best], v[2][best], v[3][best]]
}

/// A rotation whose columns are the given axes (they must be orthonormal and right-handed).
pub(crate) fn rotation_from_axes(x: Vec3, y: Vec3, z: Vec3) -> Quat {
    Quat::from_mat3(&Mat3::from_cols(x, y, z)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_similarity() {
        let truth = Similarity {
            scale: 2.5,
            rotation: Quat::from_euler(glam::EulerRot::YXZ, 1.1, -0.4, 2.0),
            translation: Vec3::new(3.0, -7.0, 0.5),
        };
        let src: Vec<Vec3> = (0..40)
            .map(|i| {
                let f = i as f32;
                Vec3::new((f * 0.37).sin() * 5.0, (f * 0.91).cos() * 3.0, f * 0.1)
            })
            .collect();
        let dst: Vec<Vec3> = src.iter().map(|p| truth.apply(*p)).collect();
        let fit = fit_similarity(&src, &dst, &vec![1.0; src.len()]).unwrap();
        for p in &src {
            assert!((fit.apply(*p) - truth.apply(*p)).length() < 1e-3);
            assert!((fit.inverse().apply(fit.apply(*p)) - *p).length() < 1e-3);
        }
        assert!((fit.scale - 2.5).abs() < 1e-4);
    }
}
