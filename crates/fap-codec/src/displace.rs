//! FAP values → feature-point motion on a given face, and the inverse.

use std::collections::HashMap;

use glam::{Mat4, Quat, Vec3};
use hypoface_core::{
    FeaturePointId, JAW_GROUP, LEFT_EYE_GROUP, RIGHT_EYE_GROUP, RIGID_GROUP_COUNT, RigidTransform, SKULL_GROUP,
};

use crate::fapu::fp;
use crate::{AU_RAD, FapError, FapFrame, FapId, Fapu, FapuKind, PositiveDirection};

/// A neutral face as the FAPs see it: feature points, FAPU and the rotation pivots.
#[derive(Clone, Debug)]
pub struct FaceGeometry {
    /// Neutral feature-point positions (model units).
    pub points: HashMap<FeaturePointId, Vec3>,
    /// FAPU measured on them.
    pub fapu: Fapu,
    /// Centre of the left eyeball (eyeball FAPs 23, 25 rotate the pupil 3.5 about it).
    pub left_eye_center: Vec3,
    /// Centre of the right eyeball.
    pub right_eye_center: Vec3,
    /// Centre of head rotation (7.1, top of the spine).
    pub head_pivot: Vec3,
    /// The jaw's hinge (the condyles' axis, parallel to x): open_jaw rotates the jaw about it.
    pub jaw_hinge: Vec3,
}

/// Feature points carried by the jaw: chin and jaw line, the lower lip, lower teeth and tongue. open_jaw rotates them
/// about the hinge; the lower-lip FAPs then move the lip relative to where the jaw put it.
pub const JAW_POINTS: [&str; 18] = [
    "2.1", "2.3", "2.8", "2.9", "2.10", "2.11", "2.12", "2.13", "2.14", "8.2", "8.7", "8.8", "9.9", "9.11", "6.1",
    "6.2", "6.3", "6.4",
];

/// The jaw angle θ (radians, opening positive, about +x) that drops `chin` (relative to the hinge) by `drop` along −y.
pub fn jaw_angle_for_drop(chin_from_hinge: Vec3, drop: f32) -> f32 {
    let (qy, qz) = (chin_from_hinge.y, chin_from_hinge.z);
    let f = |t: f32| qy * (1.0 - t.cos()) + qz * t.sin() - drop;
    // The drop grows with θ up to the angle where the chin passes straight below the hinge: bisect below it; a drop
    // beyond the largest possible saturates there.
    let peak = qz.atan2(-qy).clamp(0.05, 1.5);
    let (mut lo, mut hi) = (-0.5f32.min(peak), peak);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 { hi = mid } else { lo = mid }
    }
    0.5 * (lo + hi)
}

/// The face after a frame's FAPs: moved feature points, plus the rigid rotations a renderer applies to the parts.
#[derive(Clone, Debug)]
pub struct FacePose {
    /// Every feature point, moved (head rotation included).
    pub points: HashMap<FeaturePointId, Vec3>,
    /// Head rotation about [`FaceGeometry::head_pivot`] (FAPs 48–50).
    pub head_rotation: Quat,
    /// Left eyeball rotation about its centre, in head space (FAPs 23, 25).
    pub left_eye_rotation: Quat,
    /// Right eyeball rotation (FAPs 24, 26).
    pub right_eye_rotation: Quat,
    /// Left eyeball translation (FAP 27), head space.
    pub left_eye_offset: Vec3,
    /// Right eyeball translation (FAP 28).
    pub right_eye_offset: Vec3,
    /// Pupil scale factors (FAPs 29, 30): 1 + value·IRISD/IRISD0.
    pub pupil_scale: [f32; 2],
    /// The jaw's opening angle about [`FaceGeometry::jaw_hinge`] (radians, about +x), from open_jaw.
    pub jaw_rotation_rad: f32,
}

impl FaceGeometry {
    /// Measures FAPU on `points` and places the pivots: eyeball centres one iris diameter behind the pupils (an adult
    /// eyeball's radius ≈ the iris diameter, 12 mm), the head pivot at 7.1, or where the face lacks it, below the
    /// eyes at chin height and 1.5 ES0 behind the pupils.
    pub fn new(points: HashMap<FeaturePointId, Vec3>) -> Result<FaceGeometry, FapError> {
        let fapu = Fapu::measure(&points)?;
        let pupil = |n: &str| {
            points
                .get(&fp(n))
                .copied()
                .ok_or_else(|| FapError::MissingFeaturePoint(n.into()))
        };
        let (l, r) = (pupil("3.5")?, pupil("3.6")?);
        let back = Vec3::new(0.0, 0.0, fapu.IRISD0);
        let head_pivot = match points.get(&fp("7.1")) {
            Some(p) => *p,
            None => {
                let chin_y = points
                    .get(&fp("2.1"))
                    .map(|p| p.y)
                    .unwrap_or((l.y + r.y) * 0.5 - 2.0 * fapu.ENS0);
                Vec3::new((l.x + r.x) * 0.5, chin_y, (l.z + r.z) * 0.5 - 1.5 * fapu.ES0)
            }
        };
        let jaw_hinge = match (
            points.get(&fp("2.13")),
            points.get(&fp("2.14")),
            points.get(&fp("9.15")),
        ) {
            // The condyles sit in front of the ears at about the height of the nose base, above the jaw angles.
            (Some(a), Some(b), Some(n)) => Vec3::new(0.0, n.y, (a.z + b.z) * 0.5),
            _ => Vec3::new(0.0, (l.y + r.y) * 0.5 - fapu.ENS0, (l.z + r.z) * 0.5 - 1.1 * fapu.ES0),
        };
        Ok(FaceGeometry {
            jaw_hinge,
            left_eye_center: l - back,
            right_eye_center: r - back,
            head_pivot,
            fapu,
            points,
        })
    }

    /// Applies a frame's low-level FAPs. open_jaw (FAP 3, the chin's drop in MNS) turns the jaw about its hinge,
    /// carrying [`JAW_POINTS`]; the other translation FAPs then move their feature point along the FAP's positive
    /// direction by value × FAPU; eyeball yaw/pitch rotate the pupils about the eyeball centres; tongue roll raises
    /// 6.3 and 6.4 by the angle × half the tongue width; head pitch/yaw/roll (R = yaw·pitch·roll) turn everything
    /// about the head pivot last. An expression (FAP 2) is first expanded into the low-level FAPs the frame leaves
    /// unset ([`crate::expand_expression`]); a viseme (FAP 1) needs a face's own shape table and is not applied here.
    pub fn apply(&self, frame: &FapFrame) -> FacePose {
        if frame.expression.is_some() {
            return self.apply_low_level(&crate::expand_expression(frame, self));
        }
        self.apply_low_level(frame)
    }

    fn apply_low_level(&self, frame: &FapFrame) -> FacePose {
        let mut pts = self.points.clone();
        let value = |id: FapId| frame.get(id).unwrap_or(0.0);
        let unit = |k: FapuKind| self.fapu.unit(k);
        // The jaw first: open_jaw is the chin's drop; the jaw turns about its hinge and carries its points.
        let jaw = self.jaw_rotation(value(FapId::OPEN_JAW));
        if jaw != 0.0 {
            let q = Quat::from_rotation_x(jaw);
            for n in JAW_POINTS {
                if let Some(p) = pts.get_mut(&fp(n)) {
                    *p = self.jaw_hinge + q * (*p - self.jaw_hinge);
                }
            }
        }
        for (id, v) in frame.iter() {
            let info = id.info();
            if id == FapId::OPEN_JAW {
                continue;
            }
            let Some(name) = info.feature_point else {
                continue;
            };
            if matches!(
                info.direction,
                PositiveDirection::Growing | PositiveDirection::ConcaveUpward | PositiveDirection::None
            ) {
                continue;
            }
            if let Some(p) = pts.get_mut(&fp(name)) {
                *p += Vec3::from_array(info.direction.vector()) * (v * unit(info.unit));
            }
        }
        // Tongue roll: the borders curl up.
        let roll = value(FapId::TONGUE_ROLL) * AU_RAD;
        if roll != 0.0
            && let (Some(a), Some(b)) = (pts.get(&fp("6.3")).copied(), pts.get(&fp("6.4")).copied())
        {
            let lift = roll.tan() * (a - b).length() * 0.5;
            for n in ["6.3", "6.4"] {
                if let Some(p) = pts.get_mut(&fp(n)) {
                    p.y += lift;
                }
            }
        }
        // Eyeballs: yaw positive = towards the face's left (+x) about +y; pitch positive = down, about +x.
        let eye = |yaw: FapId, pitch: FapId| {
            Quat::from_rotation_y(value(yaw) * AU_RAD) * Quat::from_rotation_x(value(pitch) * AU_RAD)
        };
        let (lq, rq) = (
            eye(FapId::YAW_L_EYEBALL, FapId::PITCH_L_EYEBALL),
            eye(FapId::YAW_R_EYEBALL, FapId::PITCH_R_EYEBALL),
        );
        let (lo, ro) = (
            Vec3::Z * value(FapId::THRUST_L_EYEBALL) * unit(FapuKind::Es),
            Vec3::Z * value(FapId::THRUST_R_EYEBALL) * unit(FapuKind::Es),
        );
        for (n, q, c, o) in [
            ("3.5", lq, self.left_eye_center, lo),
            ("3.6", rq, self.right_eye_center, ro),
        ] {
            if let Some(p) = pts.get_mut(&fp(n)) {
                *p = c + o + q * (*p - c);
            }
        }
        // Head: pitch positive = down (about +x), yaw positive = left (about +y), roll positive = right (about +z).
        let head = Quat::from_rotation_y(value(FapId::HEAD_YAW) * AU_RAD)
            * Quat::from_rotation_x(value(FapId::HEAD_PITCH) * AU_RAD)
            * Quat::from_rotation_z(value(FapId::HEAD_ROLL) * AU_RAD);
        if head != Quat::IDENTITY {
            for p in pts.values_mut() {
                *p = self.head_pivot + head * (*p - self.head_pivot);
            }
        }
        let irisd = unit(FapuKind::Irisd) / self.fapu.IRISD0;
        FacePose {
            jaw_rotation_rad: jaw,
            points: pts,
            head_rotation: head,
            left_eye_rotation: lq,
            right_eye_rotation: rq,
            left_eye_offset: lo,
            right_eye_offset: ro,
            pupil_scale: [
                1.0 + value(FapId::DILATE_L_PUPIL) * irisd,
                1.0 + value(FapId::DILATE_R_PUPIL) * irisd,
            ],
        }
    }
}

impl FacePose {
    /// The rigid groups' transforms for this pose, in the order every deformer takes them (group g ≥ 1 uses entry
    /// g − 1: [`hypoface_core::JAW_GROUP`], the left and the right eye, [`hypoface_core::SKULL_GROUP`]): the jaw turns
    /// about [`FaceGeometry::jaw_hinge`], each eyeball about its centre and by its offset, and all of them with the
    /// head about [`FaceGeometry::head_pivot`]. The one place the pivots meet the pose: the CPU and GPU deformers, the
    /// renderers and every exporter take these.
    pub fn rigid_transforms(&self, face: &FaceGeometry) -> [RigidTransform; RIGID_GROUP_COUNT] {
        let about = |pivot: Vec3, m: Mat4| Mat4::from_translation(pivot) * m * Mat4::from_translation(-pivot);
        let head = about(face.head_pivot, Mat4::from_quat(self.head_rotation));
        let jaw = about(face.jaw_hinge, Mat4::from_rotation_x(self.jaw_rotation_rad));
        let eye = |c: Vec3, q: Quat, o: Vec3| Mat4::from_translation(o) * about(c, Mat4::from_quat(q));
        let mut out = [Mat4::IDENTITY.to_cols_array(); RIGID_GROUP_COUNT];
        let mut put = |group: u32, m: Mat4| out[group as usize - 1] = m.to_cols_array();
        put(JAW_GROUP, head * jaw);
        put(
            LEFT_EYE_GROUP,
            head * eye(face.left_eye_center, self.left_eye_rotation, self.left_eye_offset),
        );
        put(
            RIGHT_EYE_GROUP,
            head * eye(face.right_eye_center, self.right_eye_rotation, self.right_eye_offset),
        );
        put(SKULL_GROUP, head);
        out
    }
}

impl FaceGeometry {
    /// The same face with its eyeball centres measured elsewhere (on the eyeball meshes, when the head has them),
    /// in place of the estimate one iris diameter behind the pupils.
    pub fn with_eye_centers(mut self, left: Vec3, right: Vec3) -> FaceGeometry {
        self.left_eye_center = left;
        self.right_eye_center = right;
        self
    }

    /// The jaw angle for an open_jaw value (MNS units of chin drop).
    pub fn jaw_rotation(&self, open_jaw: f32) -> f32 {
        if open_jaw == 0.0 {
            return 0.0;
        }
        let Some(chin) = self.points.get(&fp("2.1")) else {
            return 0.0;
        };
        jaw_angle_for_drop(*chin - self.jaw_hinge, open_jaw * self.fapu.unit(FapuKind::Mns))
    }
}

/// The inverse of a translation FAP: the value (in FAPU) that moves its feature point by `displacement` along the
/// FAP's direction (the component along it; motion across it is not this FAP's).
pub fn fap_value_for_displacement(id: FapId, displacement: Vec3, fapu: &Fapu) -> f32 {
    let info = id.info();
    let u = fapu.unit(info.unit);
    let dir = Vec3::from_array(info.direction.vector());
    if u == 0.0 || dir == Vec3::ZERO {
        return 0.0;
    }
    displacement.dot(dir) / u
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn toy_face() -> HashMap<FeaturePointId, Vec3> {
        [
            ("3.1", [32.0, 40.0, 60.0]),
            ("3.3", [32.0, 28.0, 60.0]),
            ("3.5", [32.0, 34.0, 62.0]),
            ("3.6", [-32.0, 34.0, 62.0]),
            ("9.15", [0.0, -10.0, 88.0]),
            ("2.2", [0.0, -40.0, 80.0]),
            ("2.3", [0.0, -40.0, 80.0]),
            ("8.3", [25.0, -40.0, 74.0]),
            ("8.4", [-25.0, -40.0, 74.0]),
            ("2.1", [0.0, -95.0, 70.0]),
            ("7.1", [0.0, -100.0, 0.0]),
        ]
        .into_iter()
        .map(|(k, v)| (k.parse().unwrap(), Vec3::from_array(v)))
        .collect()
    }

    #[test]
    fn fapu_is_measured_on_single_axes() {
        let f = Fapu::measure(&toy_face()).unwrap();
        assert_eq!((f.IRISD0, f.ES0, f.ENS0, f.MNS0, f.MW0), (12.0, 64.0, 44.0, 30.0, 50.0));
        let mut bad = toy_face();
        bad.remove(&"8.4".parse().unwrap());
        assert!(matches!(Fapu::measure(&bad), Err(FapError::MissingFeaturePoint(_))));
        let mut flat = toy_face();
        flat.insert("3.6".parse().unwrap(), Vec3::new(40.0, 34.0, 62.0));
        assert!(matches!(Fapu::measure(&flat), Err(FapError::BadFapu { .. })));
    }

    #[test]
    fn translations_move_along_their_axis_and_invert() {
        let g = FaceGeometry::new(toy_face()).unwrap();
        let mut f = FapFrame::new();
        f.set(FapId::new(3).unwrap(), 1024.0).unwrap(); // open_jaw: the chin drops one MNS0
        f.set(FapId::new(53).unwrap(), 512.0).unwrap(); // stretch_l_cornerlip_o by MW0/2, to the face's left
        f.set(FapId::new(54).unwrap(), 512.0).unwrap();
        let pose = g.apply(&f);
        let d = |n: &str| pose.points[&n.parse().unwrap()] - g.points[&n.parse().unwrap()];
        // The jaw turns: the chin drops by MNS0 and moves back a little.
        assert!((d("2.1").y + 30.0).abs() < 1e-3, "{}", d("2.1"));
        assert!(d("2.1").z < 0.0 && pose.jaw_rotation_rad > 0.0);
        assert!((d("8.3") - Vec3::new(25.0, 0.0, 0.0)).length() < 1e-4);
        assert!((d("8.4") - Vec3::new(-25.0, 0.0, 0.0)).length() < 1e-4);
        assert!((fap_value_for_displacement(FapId::new(3).unwrap(), d("2.1"), &g.fapu) - 1024.0).abs() < 0.1);
        assert!((fap_value_for_displacement(FapId::new(54).unwrap(), d("8.4"), &g.fapu) - 512.0).abs() < 1e-2);
    }

    #[test]
    fn rotations_turn_about_their_pivots() {
        let g = FaceGeometry::new(toy_face()).unwrap();
        let mut f = FapFrame::new();
        let quarter = std::f32::consts::FRAC_PI_2 / AU_RAD;
        f.set(FapId::new(49).unwrap(), quarter).unwrap(); // head yaw 90° to the face's left
        let pose = g.apply(&f);
        let p = pose.points[&"9.15".parse().unwrap()];
        // The nose, in front of the pivot (+z), now points to +x.
        assert!(p.x > 80.0 && p.z.abs() < 1e-3, "{p}");
        let mut f = FapFrame::new();
        f.set(FapId::new(25).unwrap(), 0.2 / AU_RAD).unwrap(); // left eye looks down
        let pose = g.apply(&f);
        let pupil = pose.points[&"3.5".parse().unwrap()];
        assert!(pupil.y < 34.0);
        assert!(((pupil - g.left_eye_center).length() - 12.0).abs() < 1e-3);
    }
}
