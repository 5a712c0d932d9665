//! A reference neutral face: MPEG-4 feature points at adult mean proportions (millimetres; Farkas' craniofacial norms
//! and standard anatomy references, as collected in the project's head-proportions notes). It stands in for the
//! default head's feature points in the lip encoder's tests and `hypoface lips-to-fap` until the generated head exists.
//!
//! Origin between the pupils; x = the face's left, y up, z out of the face.

use std::collections::HashMap;

use glam::Vec3;
use hypoface_core::FeaturePointId;

/// (feature point, [x, y, z] mm) for the left side and the midline; right-side points mirror the left ones.
const LEFT_AND_MIDLINE: &[(&str, [f32; 3])] = &[
    // Chin, jaw and inner lips (group 2). Lip line 21 mm below the nose base, chin 45 mm below the lip line.
    ("2.1", [0.0, -114.0, 74.0]),
    ("2.2", [0.0, -69.0, 86.0]),
    ("2.3", [0.0, -69.0, 86.0]),
    ("2.4", [23.0, -69.0, 76.0]),
    ("2.6", [12.0, -68.5, 83.0]),
    ("2.8", [12.0, -69.5, 83.0]),
    ("2.10", [0.0, -100.0, 82.0]),
    ("2.11", [20.0, -108.0, 66.0]),
    ("2.13", [50.0, -85.0, 5.0]),
    // Eyes (group 3): pupils 63 mm apart, lids tangent to the 11.7 mm iris, opening 30 mm wide.
    ("3.1", [31.5, 5.85, 71.0]),
    ("3.3", [31.5, -5.85, 71.0]),
    ("3.5", [31.5, 0.0, 72.0]),
    ("3.7", [46.0, 0.5, 64.0]),
    ("3.9", [39.0, -5.0, 68.0]),
    ("3.11", [16.0, -0.5, 67.0]),
    ("3.13", [39.0, 5.5, 68.0]),
    // Brows (group 4), about 22 mm above the pupils.
    ("4.1", [13.0, 20.0, 80.0]),
    ("4.3", [30.0, 25.0, 78.0]),
    ("4.5", [47.0, 20.0, 68.0]),
    // Cheeks (group 5).
    ("5.1", [42.0, -45.0, 60.0]),
    ("5.3", [52.0, -15.0, 55.0]),
    // Tongue (group 6): tip at the boundary of the teeth, flat.
    ("6.1", [0.0, -72.0, 70.0]),
    ("6.2", [0.0, -74.0, 50.0]),
    ("6.3", [15.0, -73.0, 55.0]),
    // Top of the spine (group 7).
    ("7.1", [0.0, -100.0, -15.0]),
    // Outer lips (group 8): mouth 50 mm wide, upper red lip 8 mm, lower 9.5 mm.
    ("8.1", [0.0, -61.0, 90.0]),
    ("8.2", [0.0, -78.5, 88.0]),
    ("8.3", [25.0, -69.0, 75.0]),
    ("8.5", [13.0, -62.0, 86.0]),
    ("8.7", [13.0, -77.0, 84.0]),
    ("8.10", [5.0, -60.5, 89.5]),
    // Nose and teeth (group 9): nose base 48 mm below the pupils, wings 35 mm apart, tip 20 mm ahead of the base.
    ("9.1", [17.5, -42.0, 82.0]),
    ("9.3", [0.0, -38.0, 108.0]),
    ("9.5", [8.0, -47.0, 90.0]),
    ("9.7", [7.0, 2.0, 82.0]),
    ("9.8", [0.0, -64.0, 80.0]),
    ("9.9", [0.0, -80.0, 78.0]),
    ("9.10", [0.0, -69.5, 81.0]),
    ("9.11", [0.0, -69.5, 80.5]),
    ("9.12", [0.0, -15.0, 96.0]),
    ("9.13", [6.0, -25.0, 92.0]),
    ("9.15", [0.0, -48.0, 90.0]),
    // Ears (group 10).
    ("10.1", [74.0, 12.0, -5.0]),
    ("10.3", [78.0, -15.0, -22.0]),
    ("10.5", [72.0, -45.0, -8.0]),
    ("10.7", [70.0, -40.0, 0.0]),
    ("10.9", [70.0, 8.0, 2.0]),
    // Hair and skull (group 11).
    ("11.1", [0.0, 62.0, 82.0]),
    ("11.3", [40.0, 58.0, 62.0]),
    ("11.4", [0.0, 116.0, -10.0]),
    ("11.6", [0.0, 10.0, -102.0]),
];

/// The reference face's neutral feature points.
pub fn reference_face_points() -> HashMap<FeaturePointId, Vec3> {
    let mut m = HashMap::new();
    for (name, p) in LEFT_AND_MIDLINE {
        let v = Vec3::from_array(*p);
        let Ok(id) = name.parse::<FeaturePointId>() else {
            continue;
        };
        m.insert(id, v);
        let r = id.mirrored();
        if r != id {
            m.insert(r, Vec3::new(-v.x, v.y, v.z));
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Fapu;

    #[test]
    fn reference_face_is_plausible() {
        let pts = reference_face_points();
        assert!(pts.len() >= 70, "{}", pts.len());
        let f = Fapu::measure(&pts).unwrap();
        assert!((f.ES0 - 63.0).abs() < 1e-4 && (f.MW0 - 50.0).abs() < 1e-4);
        assert!(f.MNS0 < f.ENS0);
        assert!((f.IRISD0 - 11.7).abs() < 1e-4);
        // Left points sit at +x (the face's own left), their partners mirrored.
        for (name, p) in LEFT_AND_MIDLINE {
            let id: FeaturePointId = name.parse().unwrap();
            if id.mirrored() != id {
                assert!(p[0] > 0.0, "{name}");
                assert_eq!(pts[&id.mirrored()].x, -p[0]);
            }
        }
    }
}
