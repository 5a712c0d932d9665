//! Text → the deformed vertices of a mesh, every frame. The mesh here is the default head's, handed over as plain
//! arrays (positions, triangles, part labels, feature points), as an app would hand over its own.
//!
//! `cargo run --release -p hypoface --example speak_to_vertices`
use hypoface::{Face, FaceMesh, Performance, SpeakSettings, head_gen};

fn main() -> Result<(), hypoface::Error> {
    let head = head_gen::generate(&head_gen::HeadParams::default())?; // stands for your own mesh
    let mut mesh = FaceMesh::skin(head.mesh.positions.clone(), head.mesh.all_triangles());
    mesh.parts = head.mesh.parts.clone(); // upper and lower lips apart
    mesh.rigid_groups = head.mesh.rigid_groups.clone(); // jaw, eyes, skull
    let points = head.feature_points.iter().map(|(id, p)| (*id, p.position)).collect();
    let face = Face::new(mesh, points, Default::default())?;

    let text = "Bob met Pam by the map.";
    let performance = Performance::speak(text, &SpeakSettings::default(), &face.geometry)?;
    let mut vertices = face.mesh.positions.clone();
    let mut widest_mm = 0.0f32;
    for frame in &performance.stream.frames {
        face.deform(&face.pose(frame)?, &mut vertices)?;
        let moved = vertices.iter().zip(&face.mesh.positions).map(|(a, b)| a.distance(*b));
        widest_mm = widest_mm.max(moved.fold(0.0, f32::max));
    }
    println!(
        "{} frames of {} vertices for {text:?}; the farthest a vertex moved: {widest_mm:.1} mm",
        performance.stream.frames.len(),
        vertices.len()
    );
    Ok(())
}
