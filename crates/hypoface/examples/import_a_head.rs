//! Bring your own head: import a glTF/OBJ head (or, without an argument, a re-meshed variant of the default head
//! written for the purpose), find its feature points, and drive it with mouth cues. Builds without the GPL.
//!
//! `cargo run -p hypoface --no-default-features --features import --example import_a_head [HEAD.glb|HEAD.obj]`
use hypoface::import::test_heads::{VariantSpec, variant_head};
use hypoface::import::{ImportOptions, Units, import_head};
use hypoface::lipsync::import_rhubarb_tsv;
use hypoface::{Face, Performance, SpeakSettings};

/// "Bob met Pam", as Rhubarb Lip Sync writes its TSV.
const CUES: &str = "0.00\tX\n0.20\tA\n0.32\tD\n0.50\tA\n0.60\tC\n0.78\tB\n0.90\tA\n1.02\tD\n1.20\tA\n1.40\tX\n";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = match std::env::args().nth(1) {
        Some(path) => std::path::PathBuf::from(path),
        None => {
            // A head in centimetres, turned 40°, with a wider mouth: nothing of it is the default head's mesh.
            let built = variant_head(&VariantSpec {
                settings: vec!["mouth_width=54".into()],
                cell_mm: 2.0,
                units: Units::Cm,
                turn: glam::Quat::from_rotation_y(0.7),
                offset: hypoface::Vec3::new(0.0, 160.0, 0.0),
                eyes: true,
                body_vertices: 0,
                levels: 2,
                filled_mouth_open_jaw: None,
                filled_eyes: false,
            })?;
            let path = std::env::temp_dir().join("hypoface-example-head.obj");
            std::fs::write(&path, built.obj)?;
            path
        }
    };
    let head = import_head(&path, &ImportOptions::default())?;
    let face = Face::from_imported(&head)?;
    let settings = SpeakSettings {
        behaviour: false,
        ..SpeakSettings::default()
    };
    let timeline = import_rhubarb_tsv(CUES)?;
    let performance = Performance::from_timeline("Bob met Pam", timeline, Vec::new(), &settings, &face.geometry)?;
    let mut vertices = face.mesh.positions.clone();
    let mut widest = 0.0f32;
    let (upper, lower) = ("2.2".parse()?, "2.3".parse()?);
    for frame in &performance.stream.frames {
        let pose = face.pose(frame)?;
        face.deform(&pose, &mut vertices)?;
        let points = face.posed_feature_points(&pose)?;
        widest = widest.max(points[&upper].distance(points[&lower]));
    }
    println!(
        "{} frames of {} vertices; imported in {:?} with {} feature points ({} missing), mouth {:?}; the lips part up to {widest:.1} mm",
        performance.stream.frames.len(),
        vertices.len(),
        head.units,
        head.feature_points.len(),
        head.missing.len(),
        head.mouth
    );
    Ok(())
}
