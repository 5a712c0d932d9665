//! Rigid groups: the parts of a head that no patch takes and that move as one body. Every hypoface head uses the
//! same numbering, so a pose's transforms ([`crate::RigidTransform`], group g ≥ 1 uses `rigid[g − 1]`) mean the same
//! thing on every mesh.

use glam::Vec3;

/// Vertices that stay where they are (or follow the net, when bound).
pub const STATIC_GROUP: u32 = 0;
/// The jaw: lower teeth and gums, the tongue; turned by open_jaw about the jaw hinge.
pub const JAW_GROUP: u32 = 1;
/// The left eyeball (the face's own left), turned about its centre.
pub const LEFT_EYE_GROUP: u32 = 2;
/// The right eyeball.
pub const RIGHT_EYE_GROUP: u32 = 3;
/// Parts fixed to the skull (upper teeth and gums, the mouth's roof): they turn with the head only.
pub const SKULL_GROUP: u32 = 4;
/// How many rigid transforms a pose carries (groups 1 to 4).
pub const RIGID_GROUP_COUNT: usize = 4;

/// The centre of the sphere that best fits the vertices of rigid group `group` (least squares, algebraic form), if the
/// group has enough of them (8) to fit one: how every head measures its eyeballs' centres, the pivots of the eye FAPs.
pub fn sphere_center(positions: &[Vec3], rigid_groups: &[u32], group: u32) -> Option<Vec3> {
    let pts: Vec<Vec3> = positions
        .iter()
        .zip(rigid_groups)
        .filter(|(_, g)| **g == group)
        .map(|(p, _)| *p)
        .collect();
    if pts.len() < 8 {
        return None;
    }
    // |p|² = 2c·p + k, solved in f64 through the normal equations of [2p 1]·[c k] = |p|², relative to the mean.
    let mean = pts.iter().copied().sum::<Vec3>() / pts.len() as f32;
    let mut a = [[0f64; 4]; 4];
    let mut b = [0f64; 4];
    for p in &pts {
        let q = *p - mean;
        let row = [2.0 * q.x as f64, 2.0 * q.y as f64, 2.0 * q.z as f64, 1.0];
        let rhs = q.length_squared() as f64;
        for i in 0..4 {
            b[i] += row[i] * rhs;
            for j in 0..4 {
                a[i][j] += row[i] * row[j];
            }
        }
    }
    let x = solve4(a, b)?;
    let c = mean + Vec3::new(x[0] as f32, x[1] as f32, x[2] as f32);
    c.is_finite().then_some(c)
}

/// Gaussian elimination with partial pivoting; None for a singular system.
fn solve4(mut a: [[f64; 4]; 4], mut b: [f64; 4]) -> Option<[f64; 4]> {
    for col in 0..4 {
        let piv = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() < 1e-9 {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        let pivot = a[col];
        for r in col + 1..4 {
            let f = a[r][col] / pivot[col];
            for (x, p) in a[r][col..].iter_mut().zip(&pivot[col..]) {
                *x -= f * p;
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0f64; 4];
    for r in (0..4).rev() {
        let s: f64 = (r + 1..4).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_centre_of_points_on_a_sphere_is_found() {
        let c = Vec3::new(32.0, 1.0, 60.0);
        let (mut pts, mut groups) = (Vec::new(), Vec::new());
        for i in 0..12 {
            for j in 1..8 {
                let (th, ph) = (i as f32 * 0.52, j as f32 * 0.39);
                pts.push(c + 12.0 * Vec3::new(ph.sin() * th.cos(), ph.cos(), ph.sin() * th.sin()));
                groups.push(LEFT_EYE_GROUP);
            }
        }
        let got = sphere_center(&pts, &groups, LEFT_EYE_GROUP).unwrap_or(Vec3::NAN);
        assert!((got - c).length() < 1e-3, "{got}");
        assert_eq!(sphere_center(&pts, &groups, RIGHT_EYE_GROUP), None);
        // Points on a plane fit no sphere.
        let flat: Vec<Vec3> = (0..20).map(|k| Vec3::new(k as f32, (k * k % 7) as f32, 0.0)).collect();
        assert_eq!(sphere_center(&flat, &[JAW_GROUP; 20], JAW_GROUP), None);
    }
}
