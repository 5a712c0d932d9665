//! The head's named anthropometric parameters (adult means, millimetres; the project's head-proportions notes:
//! Farkas' craniofacial norms and standard anatomy references). Every generated distance derives from these.

use serde::{Deserialize, Serialize};

/// Proportions of the generated head. Origin between the pupils; x = the face's left, y up, z out of the face.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeadParams {
    /// Pupil to pupil (ES0).
    pub pupil_distance: f32,
    /// Depth of the pupils (z of the eyeballs' front).
    pub pupil_z: f32,
    /// Eye opening width, inner to outer corner.
    pub eye_width: f32,
    /// Iris diameter (= IRISD0: the neutral lids are tangent to the iris).
    pub iris_diameter: f32,
    /// Eyeball diameter.
    pub eyeball_diameter: f32,
    /// Pupils to nose base, vertical (ENS0).
    pub eye_to_nose_base: f32,
    /// Nose base to lip line, vertical (MNS0).
    pub nose_base_to_lips: f32,
    /// Lip line to chin.
    pub lips_to_chin: f32,
    /// Mouth width, corner to corner (MW0).
    pub mouth_width: f32,
    /// Nose tip protrusion ahead of the nose base.
    pub nose_protrusion: f32,
    /// Nose width at the wings.
    pub nose_width: f32,
    /// Head breadth (widest, above the ears).
    pub head_breadth: f32,
    /// Head length, glabella to the back of the skull.
    pub head_length: f32,
    /// Head height, vertex to chin.
    pub head_height: f32,
    /// Jaw width at the angles.
    pub jaw_width: f32,
    /// Face width at the cheekbones.
    pub cheekbone_width: f32,
    /// Upper red-lip height.
    pub upper_lip_height: f32,
    /// Lower red-lip height.
    pub lower_lip_height: f32,
    /// Dental arch width at the first molars.
    pub arch_width: f32,
    /// Arch depth, incisors to first molars.
    pub arch_depth: f32,
    /// Visible height of the upper incisors.
    pub incisor_height: f32,
    /// Neck radius.
    pub neck_radius: f32,
}

impl Default for HeadParams {
    fn default() -> Self {
        HeadParams {
            pupil_distance: 63.0,
            pupil_z: 72.0,
            eye_width: 30.0,
            iris_diameter: 11.7,
            eyeball_diameter: 24.0,
            eye_to_nose_base: 48.0,
            nose_base_to_lips: 21.0,
            lips_to_chin: 45.0,
            mouth_width: 50.0,
            nose_protrusion: 20.0,
            nose_width: 35.0,
            head_breadth: 150.0,
            head_length: 190.0,
            head_height: 230.0,
            jaw_width: 100.0,
            cheekbone_width: 135.0,
            upper_lip_height: 8.0,
            lower_lip_height: 9.5,
            arch_width: 50.0,
            arch_depth: 27.0,
            incisor_height: 10.5,
            neck_radius: 52.0,
        }
    }
}

impl HeadParams {
    /// y of the lip line.
    pub fn lip_y(&self) -> f32 {
        -(self.eye_to_nose_base + self.nose_base_to_lips)
    }

    /// y of the chin's bottom.
    pub fn chin_y(&self) -> f32 {
        self.lip_y() - self.lips_to_chin
    }

    /// y of the top of the skull.
    pub fn vertex_y(&self) -> f32 {
        self.chin_y() + self.head_height
    }

    /// Centre of the left eyeball (+x); the right one mirrors it.
    pub fn left_eye_center(&self) -> glam::Vec3 {
        glam::Vec3::new(
            self.pupil_distance * 0.5,
            0.0,
            self.pupil_z - self.eyeball_diameter * 0.5,
        )
    }

    /// The parameters' names, as [`HeadParams::set`] takes them.
    pub fn names() -> Vec<String> {
        match serde_json::to_value(HeadParams::default()) {
            Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
            _ => Vec::new(),
        }
    }

    /// Sets the parameter called `name` (a field name, e.g. `mouth_width`) to `value_mm`.
    pub fn set(&mut self, name: &str, value_mm: f32) -> Result<(), crate::HeadError> {
        let unknown = || crate::HeadError::UnknownParameter {
            name: name.to_string(),
            known: HeadParams::names().join(", "),
        };
        if !value_mm.is_finite() || value_mm <= 0.0 {
            return Err(crate::HeadError::BadParameter {
                name: name.to_string(),
                value: value_mm.to_string(),
            });
        }
        let mut v = serde_json::to_value(*self).map_err(|_| unknown())?;
        let slot = v.get_mut(name).ok_or_else(unknown)?;
        *slot = serde_json::json!(value_mm);
        *self = serde_json::from_value(v).map_err(|_| unknown())?;
        Ok(())
    }

    /// Applies `name=value` settings, e.g. `["mouth_width=56"]`.
    pub fn with_settings<S: AsRef<str>>(mut self, settings: &[S]) -> Result<HeadParams, crate::HeadError> {
        for setting in settings {
            let setting = setting.as_ref();
            let bad = || crate::HeadError::BadParameter {
                name: setting.to_string(),
                value: "(no value; expected NAME=MILLIMETRES)".to_string(),
            };
            let (name, value) = setting.split_once('=').ok_or_else(bad)?;
            let value: f32 = value.trim().parse().map_err(|_| crate::HeadError::BadParameter {
                name: name.trim().to_string(),
                value: value.to_string(),
            })?;
            self.set(name.trim(), value)?;
        }
        Ok(self)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;

    #[test]
    fn settings_change_one_parameter_and_reject_bad_ones() {
        let p = HeadParams::default()
            .with_settings(&["mouth_width=56", " pupil_distance = 66 "])
            .unwrap();
        assert_eq!((p.mouth_width, p.pupil_distance), (56.0, 66.0));
        assert_eq!(p.eye_width, HeadParams::default().eye_width);
        assert!(HeadParams::names().contains(&"jaw_width".to_string()));
        let e = HeadParams::default()
            .with_settings(&["mouth_wdth=56"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("mouth_wdth") && e.contains("mouth_width"), "{e}");
        assert!(HeadParams::default().with_settings(&["mouth_width"]).is_err());
        assert!(HeadParams::default().with_settings(&["mouth_width=wide"]).is_err());
        assert!(HeadParams::default().with_settings(&["mouth_width=-3"]).is_err());
    }
}
