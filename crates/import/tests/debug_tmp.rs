mod support;
use glam::{Quat, Vec3};
use support::*;
#[test]
fn dbg() {
    for s in [&[][..], &["mouth_width=46", "lips_to_chin=52", "head_breadth=142", "nose_width=31"][..], &["mouth_width=56", "nose_protrusion=24"][..]] {
    let v = Variant { name: "dbg", settings: s, cell_mm: 1.8, units: "mm", turn: Quat::IDENTITY, offset: Vec3::ZERO, eyes: true };
    let head = variant_head(&v);
    let imp = hypoface_import::import_head(&head.file, &Default::default()).unwrap();
    let f = imp.feature_points_in_file();
    for n in ["2.1", "2.10", "8.2", "8.3", "8.10", "2.4"] { let id = n.parse().unwrap(); println!("{s:?} {n} truth {} found {}", head.truth[&id], f[&id]); }
    }
}
