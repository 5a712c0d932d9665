//! Prints the default head's submeshes with their face and triangle counts.
fn main() -> Result<(), hypoface_head_gen::HeadError> {
    let head = hypoface_head_gen::generate(&hypoface_head_gen::HeadParams::default())?;
    let mut total = 0;
    for s in &head.mesh.submeshes {
        let t = s.triangles().len();
        total += t;
        println!(
            "{:12} {:10} {:6} faces {:6} triangles",
            s.name,
            s.material,
            s.faces.len(),
            t
        );
    }
    println!("{} vertices, {total} triangles", head.mesh.positions.len());
    Ok(())
}
