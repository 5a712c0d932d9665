//! Prints the default head's submeshes with their face and triangle counts, the control cage's size, and how far the
//! subdivided skin lies from the points the cage was cast on.
fn main() -> Result<(), hypoface_head_gen::HeadError> {
    let params = hypoface_head_gen::HeadParams::default();
    let head = hypoface_head_gen::generate(&params)?;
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
    // The cage again (generation starts with it, so its vertices have the same indices).
    let mut cage = hypoface_head_gen::HeadMesh::default();
    let layout = hypoface_head_gen::build_skin(&params, &mut cage);
    let quads: usize = cage
        .submeshes
        .iter()
        .map(|s| s.faces.iter().filter(|f| f.len() == 4).count())
        .sum();
    let mut d: Vec<f32> = layout
        .cage_vertices
        .iter()
        .map(|&v| (cage.positions[v as usize] - head.mesh.positions[v as usize]).length())
        .collect();
    d.sort_by(f32::total_cmp);
    println!(
        "cage: {} vertices, {quads} quads; subdivided skin to cast points: median {:.2} mm, 95th percentile {:.2} mm, max {:.2} mm",
        d.len(),
        d[d.len() / 2],
        d[d.len() * 95 / 100],
        d[d.len() - 1]
    );
    Ok(())
}
