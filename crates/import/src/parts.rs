//! Parts a head lacks, taken from the template: the mouth cavity, teeth, gums and tongue for a head without a mouth
//! inside, the eyeballs for a head without eyes. They follow the fit: bound template vertices (the cavity) through
//! the fitted net, rigid ones (teeth, tongue, eyes) with the motion of the net points around them, so they sit where
//! the imported face has its mouth and eyes, at its size.

use glam::Vec3;
use hypoface_core::PartLabel;

use crate::template::{Template, deformed};

/// Parts taken from the template, in the template frame.
#[derive(Clone, Debug, Default)]
pub(crate) struct AddedParts {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    pub parts: Vec<PartLabel>,
    pub rigid_groups: Vec<u32>,
    pub colors: Vec<[f32; 3]>,
}

/// The template's vertices labelled with one of `labels`, moved by the fit (`points`: the fitted net).
pub(crate) fn added_parts(template: &Template, points: &[Vec3], labels: &[PartLabel]) -> AddedParts {
    let mut out = AddedParts::default();
    let mut index = vec![u32::MAX; template.positions.len()];
    for (k, p) in template.positions.iter().enumerate() {
        let part = template.parts[k];
        if !labels.contains(&part) {
            continue;
        }
        let moved = match &template.bound[k] {
            Some(s) => deformed(s, points),
            None => *p + crate::import::local_motion(&template.points, points, *p),
        };
        index[k] = out.positions.len() as u32;
        out.positions.push(moved);
        out.parts.push(part);
        out.rigid_groups.push(template.rigid_groups[k]);
        let m = template.materials[k];
        out.colors.push([m[0], m[1], m[2]]);
    }
    for t in &template.triangles {
        let m = t.map(|i| index[i as usize]);
        if m.iter().all(|&i| i != u32::MAX) {
            out.triangles.push(m);
        }
    }
    out
}
