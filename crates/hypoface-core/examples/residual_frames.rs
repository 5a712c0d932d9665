//! Compares the paper's world-axis residuals with residuals stored in the surface frame on a wide jaw opening.
//!
//! `cargo run --release -p hypoface-core --example residual_frames`
//!
//! The synthetic head's lower three grid lines of feature points (the "jaw") rotate rigidly by 25° about a hinge axis
//! behind the face. A vertex bound to a patch whose support lies entirely on the jaw should follow the same rigid
//! motion; the error against that rigid truth measures how well each residual storage follows the skin.
#![allow(clippy::expect_used, reason = "example")]

use hypoface_core::{BindOptions, DeformForm, Deformer, ResidualFrame, SyntheticHeadOptions, Vec3, synthetic_head};

fn main() {
    let head = synthetic_head(&SyntheticHeadOptions {
        vertices: 50_000,
        bump: 4.0,
        ..Default::default()
    });
    let hinge = Vec3::new(0.0, -20.0, -10.0);
    let angle_rad = 25f32.to_radians();
    let jaw = glam::Quat::from_rotation_x(angle_rad);
    // Grid lines 0..=2 (9 points each) are the jaw.
    let jaw_points: Vec<bool> = (0..head.neutral_points.len()).map(|i| i / 9 <= 2).collect();
    let moved: Vec<Vec3> = head
        .neutral_points
        .iter()
        .zip(&jaw_points)
        .map(|(p, &j)| if j { hinge + jaw * (*p - hinge) } else { *p })
        .collect();
    println!(
        "jaw opening {:.0} deg; vertices on fully rigid patches, error vs rigid motion (model units, mm):",
        25.0
    );
    for rf in [ResidualFrame::World, ResidualFrame::Surface] {
        let b = head
            .bind(&BindOptions {
                residual_frame: rf,
                ..Default::default()
            })
            .expect("binds");
        let rigid: Vec<bool> = b
            .records
            .iter()
            .map(|r| {
                r.patch != hypoface_core::NO_PATCH
                    && head.net.patches[r.patch as usize]
                        .support
                        .iter()
                        .all(|&j| jaw_points[j as usize])
            })
            .collect();
        let mut d = Deformer::new(head.net.clone(), b);
        let mut out = vec![Vec3::ZERO; head.positions.len()];
        d.deform(&moved, DeformForm::Direct, hypoface_core::Execution::Parallel, &mut out)
            .expect("deforms");
        let errs: Vec<f32> = out
            .iter()
            .zip(&head.positions)
            .zip(&rigid)
            .filter(|(_, r)| **r)
            .map(|((o, p), _)| (*o - (hinge + jaw * (*p - hinge))).length())
            .collect();
        let max = errs.iter().copied().fold(0.0, f32::max);
        let mean = errs.iter().sum::<f32>() / errs.len().max(1) as f32;
        println!("  {rf:?}: {} vertices, max {max:.4}, mean {mean:.4}", errs.len());
    }
}
