//! Which way the imported head looks, which way is up, where it is and how big: the symmetry plane gives the face's
//! left–right axis; every front/up direction in that plane (and both senses) seeds a similarity ICP of the
//! template's face onto the mesh, and the closest fit wins. Left and right follow from up and front (x = y × z), so
//! names in the file never decide them.

use glam::Vec3;
use rayon::prelude::*;

use crate::field::DistanceField;
use crate::similarity::{Similarity, fit_similarity, rotation_from_axes};
use crate::spatial::TriangleGrid;
use crate::template::Template;

/// Up to this many points of the target (spread over its vertices) test a symmetry plane.
const SYMMETRY_SAMPLES: usize = 1500;
/// ICP pairs a template point only with mesh points this close (template millimetres): far pairs cannot be right
/// and are slow to find.
const ICP_CAP_MM: f32 = 20.0;
/// Scoring a seed counts a template point farther than this (template millimetres) as this far.
const SCORE_CAP_MM: f32 = 8.0;
/// Front directions tried in the symmetry plane (each with both senses of up).
const FRONT_STEPS: usize = 24;

/// The pose found: template frame → file coordinates, and how well the template's face fits there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Placement {
    pub template_to_file: Similarity,
    /// Median distance of the template's face samples from the mesh, in template millimetres.
    pub median_mm: f32,
}

/// Every `step`-th index so that about `n` remain.
pub(crate) fn spread(len: usize, n: usize) -> impl Iterator<Item = usize> {
    let step = len.div_ceil(n.max(1)).max(1);
    (0..len).step_by(step)
}

/// The normal of the plane the mesh is most symmetric about (through its centroid), and the centroid.
pub(crate) fn symmetry_plane(grid: &TriangleGrid, field: &DistanceField) -> (Vec3, Vec3) {
    let pos = grid.positions();
    let used: Vec<Vec3> = spread(pos.len(), SYMMETRY_SAMPLES).map(|i| pos[i]).collect();
    let centroid = used.iter().copied().sum::<Vec3>() / used.len().max(1) as f32;
    let cap = grid.diagonal() * 0.05;
    let score = |n: Vec3, offset: f32| -> f32 {
        let mut d: Vec<f32> = used
            .iter()
            .map(|p| {
                let s = (*p - centroid).dot(n) - offset;
                let q = *p - n * (2.0 * s);
                (field.closest(q) - q).length().min(cap)
            })
            .collect();
        d.sort_by(f32::total_cmp);
        d[..d.len() * 9 / 10].iter().sum::<f32>()
    };
    // A Fibonacci hemisphere of normals.
    let count = 400;
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let candidates: Vec<Vec3> = (0..count)
        .map(|i| {
            let z = 1.0 - (i as f32 + 0.5) / count as f32;
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as f32;
            Vec3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect();
    let scored: Vec<(f32, Vec3)> = candidates.par_iter().map(|n| (score(*n, 0.0), *n)).collect();
    let (mut best_score, mut best) = scored
        .iter()
        .copied()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap_or((0.0, Vec3::X));
    // Refine: perturb the normal with shrinking steps.
    let mut step = 0.08;
    while step > 0.002 {
        let (u, v) = best.any_orthonormal_pair();
        let trials: Vec<Vec3> = [u, -u, v, -v].iter().map(|d| (best + *d * step).normalize()).collect();
        let found = trials
            .par_iter()
            .map(|n| (score(*n, 0.0), *n))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        match found {
            Some((s, n)) if s < best_score => {
                best_score = s;
                best = n;
            }
            _ => step *= 0.5,
        }
    }
    (best, centroid)
}

/// Fits the template's face to the mesh from every front/up seed in the symmetry plane; the best placement.
pub(crate) fn place(template: &Template, grid: &TriangleGrid) -> Option<Placement> {
    let field = DistanceField::new(grid.positions(), grid.triangles());
    let (normal, centroid) = symmetry_plane(grid, &field);
    let pos = grid.positions();
    // The mesh's extent across the symmetry plane against the template's head breadth gives the scale seed.
    let (lo, hi) = pos
        .iter()
        .map(|p| (*p - centroid).dot(normal))
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), d| (lo.min(d), hi.max(d)));
    // The template head's extent (face and the rest of the skin) and its front.
    let (t_lo, t_hi) = template.face.iter().chain(&template.rest).fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), s| (lo.min(s.position), hi.max(s.position)),
    );
    let (template_bottom, template_top) = (t_lo.y, t_hi.y);
    let scale0 = (hi - lo) / (t_hi.x - t_lo.x).max(1e-6);
    let face_samples: Vec<Vec3> = spread(template.face.len(), 400)
        .map(|i| template.face[i].position)
        .collect();
    let face_centroid = face_samples.iter().copied().sum::<Vec3>() / face_samples.len().max(1) as f32;
    let all_centroid = template
        .face
        .iter()
        .chain(&template.rest)
        .map(|s| s.position)
        .sum::<Vec3>()
        / (template.face.len() + template.rest.len()).max(1) as f32;
    let template_front = template
        .face
        .iter()
        .map(|s| s.position.z)
        .fold(f32::NEG_INFINITY, f32::max);
    let (e1, e2) = normal.any_orthonormal_pair();
    let mut seeds = Vec::new();
    let mut crown_seeds = Vec::new();
    for k in 0..FRONT_STEPS {
        let a = std::f32::consts::TAU * k as f32 / FRONT_STEPS as f32;
        let z = e1 * a.cos() + e2 * a.sin();
        for up_sign in [1.0, -1.0] {
            let y = normal.cross(z) * up_sign;
            let x = y.cross(z);
            // Template axes in file coordinates: template x ↦ x, y ↦ y, z ↦ z.
            let rotation = rotation_from_axes(x, y, z);
            for anchor in [face_centroid, all_centroid] {
                let s = Similarity {
                    scale: scale0,
                    rotation,
                    translation: Vec3::ZERO,
                };
                let translation = centroid - s.apply(anchor);
                seeds.push(Similarity { translation, ..s });
            }
            // A head on a body: the template's crown at the mesh's top along this up, at smaller scales too (the
            // mesh's width across the symmetry plane is then the shoulders' or the arms').
            let mesh_top = pos
                .iter()
                .map(|p| (*p - centroid).dot(y))
                .fold(f32::NEG_INFINITY, f32::max);
            for fraction in [1.0, 0.5, 0.33, 0.22] {
                let s = Similarity {
                    scale: scale0 * fraction,
                    rotation,
                    translation: Vec3::ZERO,
                };
                let crown = s.apply(Vec3::new(all_centroid.x, template_top, all_centroid.z));
                let goal = centroid + y * mesh_top;
                let mut translation = goal - crown;
                // Across: the head's centre on the symmetry plane. In depth: the template's nose tip at the front
                // of the mesh within the head's height under the top.
                let off = centroid - s.apply(all_centroid) - translation;
                translation += x * off.dot(x);
                let band = (template_top - template_bottom) * s.scale;
                let front = pos
                    .iter()
                    .filter(|p| (**p - centroid).dot(y) > mesh_top - band)
                    .map(|p| p.dot(z))
                    .fold(f32::NEG_INFINITY, f32::max);
                if front.is_finite() {
                    let tip = (s.apply(Vec3::new(0.0, 0.0, template_front)) + translation).dot(z);
                    translation += z * (front - tip);
                }
                crown_seeds.push(Similarity { translation, ..s });
            }
        }
    }
    let coarse_closest = |p: Vec3, _cap: f32| {
        let c = field.closest(p);
        Some((c, (c - p).length()))
    };
    let exact_closest = |p: Vec3, cap: f32| grid.closest_within(p, cap).map(|c| (c.point, c.distance));
    let coarse: Vec<Vec3> = spread(face_samples.len(), 150).map(|i| face_samples[i]).collect();
    let fitted: Vec<Placement> = seeds
        .par_iter()
        .filter_map(|seed| icp(&coarse, &coarse_closest, *seed, 8, ICP_CAP_MM))
        .collect();
    // The field's voxels are coarse beside a head on a whole body: rescore each seed with exact distances, and
    // fit the crown seeds (a head on top of the mesh, at head scales) with exact distances from the start.
    let sparse: Vec<Vec3> = spread(coarse.len(), 60).map(|i| coarse[i]).collect();
    // Crown seeds: two exact rounds each; the sixteen best go on.
    let mut crown_best: Vec<Placement> = crown_seeds
        .par_iter()
        .filter_map(|seed| icp(&sparse, &exact_closest, *seed, 2, ICP_CAP_MM))
        .collect();
    crown_best.sort_by(|a, b| a.median_mm.total_cmp(&b.median_mm));
    crown_best.truncate(16);
    let mut fitted: Vec<Placement> = fitted
        .par_iter()
        .filter_map(|p| icp(&coarse, &exact_closest, p.template_to_file, 0, SCORE_CAP_MM))
        .chain(
            crown_best
                .par_iter()
                .filter_map(|p| icp(&sparse, &exact_closest, p.template_to_file, 6, ICP_CAP_MM)),
        )
        .collect();
    fitted.sort_by(|a, b| a.median_mm.total_cmp(&b.median_mm));
    fitted.truncate(4);
    let refined: Vec<Placement> = fitted
        .par_iter()
        .filter_map(|p| icp(&face_samples, &exact_closest, p.template_to_file, 10, ICP_CAP_MM))
        .collect();
    let best = refined.into_iter().min_by(|a, b| a.median_mm.total_cmp(&b.median_mm))?;
    let full: Vec<Vec3> = spread(template.face.len(), 1500)
        .map(|i| template.face[i].position)
        .collect();
    icp(&full, &exact_closest, best.template_to_file, 8, ICP_CAP_MM)
}

/// Similarity ICP of template points onto the mesh (the 80 % closest pairs each round); `closest` gives a point
/// of the mesh near its argument and the distance.
pub(crate) fn icp(
    samples: &[Vec3],
    closest: &(dyn Fn(Vec3, f32) -> Option<(Vec3, f32)> + Sync),
    mut t: Similarity,
    rounds: usize,
    cap_mm: f32,
) -> Option<Placement> {
    let mut median_mm = f32::INFINITY;
    for round in 0..=rounds {
        let pairs: Vec<(Vec3, Vec3, f32)> = samples
            .iter()
            .filter_map(|p| closest(t.apply(*p), cap_mm * t.scale).map(|(c, d)| (*p, c, d)))
            .collect();
        if pairs.len() < 3 {
            return None;
        }
        let mut d: Vec<f32> = pairs.iter().map(|p| p.2).collect();
        d.sort_by(f32::total_cmp);
        median_mm = d[d.len() / 2] / t.scale;
        if round == rounds {
            break;
        }
        let cut = d[d.len() * 8 / 10];
        let (src, dst): (Vec<Vec3>, Vec<Vec3>) = pairs.iter().filter(|p| p.2 <= cut).map(|p| (p.0, p.1)).unzip();
        let weights = vec![1.0; src.len()];
        t = fit_similarity(&src, &dst, &weights)?;
        if !t.scale.is_finite() || t.scale <= 0.0 {
            return None;
        }
    }
    Some(Placement {
        template_to_file: t,
        median_mm,
    })
}
