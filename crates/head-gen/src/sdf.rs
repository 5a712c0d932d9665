//! A signed-distance description of the skin (smooth unions of ellipsoids and capsules), from the parameters.

use glam::Vec3;

use crate::HeadParams;

fn ellipsoid(p: Vec3, c: Vec3, r: Vec3) -> f32 {
    // A bound that is exact on the surface and good enough near it for ray casting.
    let q = (p - c) / r;
    let k0 = q.length();
    let k1 = ((p - c) / (r * r)).length();
    if k1 > 0.0 {
        k0 * (k0 - 1.0) / k1
    } else {
        -r.min_element()
    }
}

fn capsule(p: Vec3, a: Vec3, b: Vec3, r: f32) -> f32 {
    let (pa, ba) = (p - a, b - a);
    let h = (pa.dot(ba) / ba.dot(ba)).clamp(0.0, 1.0);
    (pa - ba * h).length() - r
}

/// Polynomial smooth minimum with blend radius `k`.
fn smin(a: f32, b: f32, k: f32) -> f32 {
    let h = (0.5 + 0.5 * (b - a) / k).clamp(0.0, 1.0);
    b + (a - b) * h - k * h * (1.0 - h)
}

/// The skin as a distance field (negative inside).
#[derive(Clone, Debug)]
pub struct HeadSdf {
    p: HeadParams,
}

impl HeadSdf {
    /// The field for `params`.
    pub fn new(params: &HeadParams) -> Self {
        HeadSdf { p: *params }
    }

    /// The upper red lip's own field.
    pub fn upper_lip(&self, q: Vec3) -> f32 {
        let p = &self.p;
        let q = Vec3::new(q.x.abs(), q.y, q.z);
        ellipsoid(
            q,
            Vec3::new(0.0, p.lip_y() + p.upper_lip_height * 0.5, 82.0),
            Vec3::new(p.mouth_width * 0.5 + 1.0, p.upper_lip_height * 0.8, 5.5),
        )
    }

    /// The lower red lip's own field.
    pub fn lower_lip(&self, q: Vec3) -> f32 {
        let p = &self.p;
        let q = Vec3::new(q.x.abs(), q.y, q.z);
        ellipsoid(
            q,
            Vec3::new(0.0, p.lip_y() - p.lower_lip_height * 0.5, 80.0),
            Vec3::new(p.mouth_width * 0.5 - 1.0, p.lower_lip_height * 0.8, 6.0),
        )
    }

    /// Distance (mm, approximate away from the surface) at `q`, symmetric in x.
    pub fn eval(&self, q: Vec3) -> f32 {
        let p = &self.p;
        let q = Vec3::new(q.x.abs(), q.y, q.z);
        let chin = p.chin_y();
        let top = p.vertex_y();
        let nose_base = -p.eye_to_nose_base;
        let back = 88.0 - p.head_length;
        // Cranium: top at the vertex, back at glabella − length, breadth at the sides.
        let cranium_c = Vec3::new(0.0, top - 96.0, (88.0 + back) * 0.5 - 4.0);
        let mut d = ellipsoid(
            q,
            cranium_c,
            Vec3::new(p.head_breadth * 0.5 - 1.0, 96.0, (88.0 - back) * 0.5),
        );
        // Face and jaw masses.
        d = smin(
            d,
            ellipsoid(
                q,
                Vec3::new(0.0, -30.0, 20.0),
                Vec3::new(p.cheekbone_width * 0.46, 62.0, 62.0),
            ),
            10.0,
        );
        d = smin(
            d,
            ellipsoid(
                q,
                Vec3::new(0.0, chin + 36.0, 28.0),
                Vec3::new(p.jaw_width * 0.5, 36.0, 50.0),
            ),
            10.0,
        );
        d = smin(
            d,
            ellipsoid(q, Vec3::new(0.0, chin + 14.0, 68.0), Vec3::new(22.0, 15.0, 16.0)),
            14.0,
        );
        // The mound of the teeth under the lips, so the skin runs from the nose base over the lips to the chin
        // without a groove.
        d = smin(
            d,
            ellipsoid(q, Vec3::new(0.0, p.lip_y(), 54.0), Vec3::new(30.0, 30.0, 28.0)),
            10.0,
        );
        // Under the jaw: the floor of the mouth running into the throat.
        d = smin(
            d,
            ellipsoid(
                q,
                Vec3::new(0.0, chin + 12.0, 22.0),
                Vec3::new(p.jaw_width * 0.4, 16.0, 46.0),
            ),
            14.0,
        );
        // Cheekbones and cheeks, blended wide so they read as soft masses.
        d = smin(
            d,
            ellipsoid(
                q,
                Vec3::new(p.cheekbone_width * 0.35, -18.0, 50.0),
                Vec3::new(16.0, 13.0, 16.0),
            ),
            18.0,
        );
        d = smin(
            d,
            ellipsoid(q, Vec3::new(34.0, nose_base + 2.0, 52.0), Vec3::new(22.0, 22.0, 20.0)),
            18.0,
        );
        // Brow ridge: an arch over each eye and the glabella between them.
        d = smin(
            d,
            ellipsoid(
                q,
                Vec3::new(p.pupil_distance * 0.46, 17.0, 70.0),
                Vec3::new(18.0, 7.0, 11.0),
            ),
            14.0,
        );
        d = smin(
            d,
            ellipsoid(q, Vec3::new(0.0, 13.0, 77.0), Vec3::new(13.0, 9.0, 9.0)),
            10.0,
        );
        // Closed lids over the eyeballs (the slits open them).
        let eye = p.left_eye_center();
        d = smin(d, (q - eye).length() - (p.eyeball_diameter * 0.5 + 1.0), 4.0);
        // Nose: bridge, tip, wings, columella.
        let tip = Vec3::new(0.0, nose_base + 10.0, 90.0 + p.nose_protrusion * 0.5);
        d = smin(
            d,
            capsule(q, Vec3::new(0.0, 4.0, 80.0), tip + Vec3::new(0.0, 2.0, -7.0), 6.5),
            6.0,
        );
        d = smin(d, (q - tip).length() - 8.0, 6.0);
        d = smin(
            d,
            ellipsoid(
                q,
                Vec3::new(p.nose_width * 0.34, nose_base + 7.0, 86.0),
                Vec3::new(6.5, 6.0, 7.0),
            ),
            8.0,
        );
        d = smin(
            d,
            capsule(
                q,
                tip + Vec3::new(0.0, -2.0, -2.0),
                Vec3::new(0.0, nose_base + 1.0, 90.0),
                4.0,
            ),
            6.0,
        );
        // Lips.
        d = smin(d, self.upper_lip(q), 9.0);
        d = smin(d, self.lower_lip(q), 9.0);
        // Ear stubs: an auricle leaning back 15°, standing off the head with a rim, its bowl (the concha) carved in.
        let ear_c = Vec3::new(p.head_breadth * 0.5 + 3.0, -10.0, -12.0);
        let (sin, cos) = 15.0f32.to_radians().sin_cos();
        let e = q - ear_c;
        let ear_q = ear_c + Vec3::new(e.x, e.y * cos + e.z * sin, -e.y * sin + e.z * cos);
        let auricle = ellipsoid(ear_q, ear_c, Vec3::new(9.0, 31.0, 17.0));
        let concha = ellipsoid(ear_q, ear_c + Vec3::new(9.0, -4.0, 2.0), Vec3::new(5.0, 11.0, 8.0));
        d = smin(d, auricle.max(-concha), 3.0);
        // Neck.
        d = smin(
            d,
            capsule(
                q,
                Vec3::new(0.0, -70.0, -18.0),
                Vec3::new(0.0, -260.0, -25.0),
                p.neck_radius,
            ),
            14.0,
        );
        d
    }
}
