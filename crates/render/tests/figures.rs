//! The default head's views and the paper's lip figures render, and say what they should.
#![allow(clippy::unwrap_used, reason = "test code")]

use hypoface_head_gen::{HeadParams, HeadRig, generate};
use hypoface_render::{render_lip_figures, render_views};

#[test]
fn the_views_and_the_lip_figures_render() {
    let rig = HeadRig::new(generate(&HeadParams::default()).unwrap()).unwrap();
    let dir = std::env::temp_dir().join(format!("hypoface-fig-{}", std::process::id()));
    let files = render_lip_figures(&rig, &dir).unwrap();
    assert_eq!(files.len(), 4);
    // With and without the extrusion the side views differ.
    let a = image::open(dir.join("fig11_w_side_extruded.png")).unwrap().to_rgb8();
    let b = image::open(dir.join("fig11_w_side_flat.png")).unwrap().to_rgb8();
    assert_ne!(a.as_raw(), b.as_raw());
    // The views with the overlay differ from those without it, and the face covers the middle of the front view.
    let plain = render_views(&rig.head, &dir.join("plain"), false).unwrap();
    let over = render_views(&rig.head, &dir.join("overlay"), true).unwrap();
    assert_eq!((plain.len(), over.len()), (3, 3));
    let p = image::open(&plain[0]).unwrap().to_rgb8();
    let o = image::open(&over[0]).unwrap().to_rgb8();
    assert_ne!(p.as_raw(), o.as_raw());
    let background = *p.get_pixel(2, 2);
    assert_ne!(*p.get_pixel(p.width() / 2, p.height() / 2), background);
    let _ = std::fs::remove_dir_all(&dir);
}
