//! `KHR_draco_mesh_compression`: a primitive's attributes and triangles decoded from its Draco stream (draco-core, a
//! pure-Rust decoder of Google's Draco bitstream, Apache-2.0), handed back as the plain accessors they replace, so
//! that everything else reads them as it reads uncompressed ones.
//!
//! The extension (Khronos, `KHR_draco_mesh_compression`): the primitive's `extensions.KHR_draco_mesh_compression`
//! names the bufferView holding the stream and, for each of the primitive's attribute semantics it compresses, the
//! stream's attribute by its unique id; the primitive's own accessors keep their type, component type and count but
//! point at no data. The stream's points are the primitive's vertices, in the stream's order; its faces the
//! triangles.

use std::collections::HashMap;

use draco_core::decode_limits::DecodeLimits;
use draco_core::decoder_buffer::DecoderBuffer;
use draco_core::draco_types::DataType;
use draco_core::geometry_indices::FaceIndex;
use draco_core::mesh::Mesh;
use draco_core::mesh_decoder::MeshDecoder;

/// What one primitive's stream decodes to.
#[derive(Debug, Default)]
pub(crate) struct DracoPrimitive {
    /// Each compressed attribute by the accessor it replaces: its values as f32 (normalized integers mapped to
    /// 0–1 or −1–1, as glTF reads them), `width` per vertex.
    pub attributes: Vec<(usize, usize, Vec<f32>)>,
    /// The triangles, three vertex indices each.
    pub indices: Vec<u32>,
    /// The vertices the stream holds.
    pub vertices: usize,
}

/// Decodes one primitive's stream. `attributes`: (accessor index, its width, the stream attribute's unique id) for
/// each semantic the extension names, `position` the one of them that is `POSITION`; the ceilings bound what a
/// stream may claim.
pub(crate) fn decode_primitive(
    stream: &[u8],
    attributes: &[(usize, usize, u32)],
    position: Option<usize>,
    max_vertices: usize,
    max_triangles: usize,
    max_bytes: usize,
) -> Result<DracoPrimitive, String> {
    let limits = DecodeLimits::default()
        .with_max_points(max_vertices as u64)
        .with_max_faces(max_triangles as u64)
        .with_max_decoded_bytes(max_bytes as u64);
    let mut buffer = DecoderBuffer::new(stream).with_limits(limits);
    let mut mesh = Mesh::new();
    MeshDecoder::new()
        .decode(&mut buffer, &mut mesh)
        .map_err(|e| format!("the Draco stream does not decode: {e}"))?;
    let vertices = mesh.num_points();
    let mut out = DracoPrimitive {
        vertices,
        ..Default::default()
    };
    for &(accessor, width, id) in attributes {
        let attribute = (0..mesh.num_attributes())
            .filter_map(|i| mesh.try_attribute(i).ok())
            .find(|a| a.unique_id() == id)
            .ok_or_else(|| format!("the stream has no attribute with unique id {id}"))?;
        let mut values = attribute.read_f32s(vertices, width);
        let range = match attribute.data_type() {
            DataType::Int8 => Some(127.0),
            DataType::Uint8 => Some(255.0),
            DataType::Int16 => Some(32767.0),
            DataType::Uint16 => Some(65535.0),
            DataType::Int32 => Some(i32::MAX as f32),
            DataType::Uint32 => Some(u32::MAX as f32),
            _ => None,
        };
        if let (true, Some(range)) = (attribute.normalized(), range) {
            for v in &mut values {
                *v = (*v / range).max(-1.0);
            }
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "attribute {id}: vertex {} is not a finite number",
                i / width.max(1)
            ));
        }
        out.attributes.push((accessor, width, values));
    }
    out.indices.reserve(mesh.num_faces() * 3);
    for f in 0..mesh.num_faces() {
        for p in mesh.face(FaceIndex(f as u32)) {
            if p.0 as usize >= vertices {
                return Err(format!("face {f} names vertex {}, past the stream's {vertices}", p.0));
            }
            out.indices.push(p.0);
        }
    }
    if let Some((_, _, positions)) = position.and_then(|k| out.attributes.get(k)) {
        rejoin_split_vertices(positions, &mut out.indices);
    }
    Ok(out)
}

/// Draco's EdgeBreaker coder takes a mesh apart where it is not a manifold (an edge with more than two triangles,
/// a vertex where two fans of triangles meet, two triangles whose windings disagree across an edge, a triangle
/// doubled back to back): it gives all but one of the fans copies of the vertices (same position), so the decoded
/// mesh has boundaries and pieces that the file's mesh did not (a re-meshed or scanned head has such places, and the
/// importer would read the boundaries as openings). Rejoined: the vertices at one position become the first of them
/// where, joined, they would not make a manifold vertex (one fan, no edge with more than two triangles or two
/// running along it the same way, no triangle twice), which is where EdgeBreaker parted them; where joined they
/// would (the two lips of a closed slit, each side's own vertex at one place), the file had them apart and they are
/// kept so.
fn rejoin_split_vertices(positions: &[f32], indices: &mut [u32]) {
    let mut first: HashMap<[u32; 3], u32> = HashMap::new();
    let canonical: Vec<u32> = positions
        .chunks_exact(3)
        .enumerate()
        .map(|(v, p)| {
            *first
                .entry([p[0].to_bits(), p[1].to_bits(), p[2].to_bits()])
                .or_insert(v as u32)
        })
        .collect();
    let canon = |v: u32| canonical.get(v as usize).copied().unwrap_or(v);
    let shared: std::collections::HashSet<u32> = canonical
        .iter()
        .enumerate()
        .filter(|(v, c)| *v as u32 != **c)
        .map(|(_, c)| *c)
        .collect();
    if shared.is_empty() {
        return;
    }
    let edge = |a: u32, b: u32| (a.min(b), a.max(b));
    // The joined mesh's edges (triangles per edge) and, for each position several vertices share, its triangles.
    let mut triangles_of_edge: HashMap<(u32, u32), u32> = HashMap::new();
    let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
    let mut around: HashMap<u32, Vec<[u32; 3]>> = HashMap::new();
    for t in indices.chunks_exact(3) {
        let j = [canon(t[0]), canon(t[1]), canon(t[2])];
        for (a, b) in [(j[0], j[1]), (j[1], j[2]), (j[2], j[0])] {
            *triangles_of_edge.entry(edge(a, b)).or_default() += 1;
            *directed.entry((a, b)).or_default() += 1;
        }
        for c in j {
            if shared.contains(&c) {
                around.entry(c).or_default().push(j);
            }
        }
    }
    let rejoin: std::collections::HashSet<u32> = around
        .iter()
        .filter(|(c, fan)| !manifold(**c, fan, &triangles_of_edge, &directed))
        .map(|(c, _)| *c)
        .collect();
    for v in indices.iter_mut() {
        let c = canon(*v);
        if rejoin.contains(&c) {
            *v = c;
        }
    }
}

/// Whether vertex `c` with its triangles `fan` (joined indices) is a manifold vertex: no edge from it with more than
/// two triangles or with two running along it the same way, no triangle twice, and the triangles one fan (their
/// edges opposite `c` one connected chain or ring). Linear in the fan's size, whatever the file claims.
fn manifold(
    c: u32,
    fan: &[[u32; 3]],
    triangles_of_edge: &HashMap<(u32, u32), u32>,
    directed: &HashMap<(u32, u32), u32>,
) -> bool {
    let edge = |a: u32, b: u32| (a.min(b), a.max(b));
    let twisted = |a: u32, b: u32| directed.get(&(a, b)).is_some_and(|&n| n > 1);
    let mut sorted: Vec<[u32; 3]> = Vec::with_capacity(fan.len());
    // Union–find over the vertices opposite `c`: each triangle joins its two.
    let mut parent: HashMap<u32, u32> = HashMap::new();
    fn root(parent: &mut HashMap<u32, u32>, mut v: u32) -> u32 {
        while let Some(&p) = parent.get(&v) {
            if p == v {
                break;
            }
            let grand = parent.get(&p).copied().unwrap_or(p);
            parent.insert(v, grand);
            v = p;
        }
        v
    }
    for t in fan {
        let others: Vec<u32> = t.iter().copied().filter(|v| *v != c).collect();
        let &[a, b] = others.as_slice() else {
            return false; // a degenerate triangle through `c`
        };
        for o in [a, b] {
            if triangles_of_edge.get(&edge(c, o)).is_some_and(|&n| n > 2) || twisted(c, o) || twisted(o, c) {
                return false;
            }
        }
        let mut st = *t;
        st.sort_unstable();
        sorted.push(st);
        parent.entry(a).or_insert(a);
        parent.entry(b).or_insert(b);
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        if ra != rb {
            parent.insert(ra, rb);
        }
    }
    sorted.sort_unstable();
    if sorted.windows(2).any(|w| w[0] == w[1]) {
        return false;
    }
    let keys: Vec<u32> = parent.keys().copied().collect();
    let mut roots = std::collections::HashSet::new();
    for v in keys {
        roots.insert(root(&mut parent, v));
    }
    roots.len() <= 1
}

/// Every primitive's decoded stream of a file: by accessor, the values and indices that replace it.
#[derive(Debug, Default)]
pub(crate) struct DracoAccessors {
    /// Attribute accessors: (width, values).
    pub floats: HashMap<usize, (usize, Vec<f32>)>,
    /// Index accessors.
    pub indices: HashMap<usize, Vec<u32>>,
    /// Triangles of primitives that name no index accessor, by (mesh, primitive).
    pub unindexed: HashMap<(usize, usize), Vec<u32>>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(points: &[[f32; 3]]) -> Vec<f32> {
        points.iter().flatten().copied().collect()
    }

    #[test]
    fn copies_of_a_vertex_where_two_fans_meet_are_joined_again() {
        // Two triangles touching at one point (a bowtie), the second fan given a copy (vertex 5) as EdgeBreaker does.
        let positions = flat(&[
            [0., 0., 0.],
            [-1., 1., 0.],
            [-1., -1., 0.],
            [1., 1., 0.],
            [1., -1., 0.],
            [0., 0., 0.],
        ]);
        let mut indices = vec![0, 2, 1, 5, 3, 4];
        rejoin_split_vertices(&positions, &mut indices);
        assert_eq!(indices, vec![0, 2, 1, 0, 3, 4]);
    }

    #[test]
    fn a_closed_slits_two_lips_at_one_place_stay_apart() {
        // Upper lip (0, 1, 2 on the line y = 0, 3 above) and lower lip (4, 5, 6 on the same places, 7 below): joined
        // they would make a manifold strip, so the file had two rows there.
        let positions = flat(&[
            [-1., 0., 0.],
            [0., 0., 0.],
            [1., 0., 0.],
            [0., 1., 0.],
            [-1., 0., 0.],
            [0., 0., 0.],
            [1., 0., 0.],
            [0., -1., 0.],
        ]);
        let mut indices = vec![0, 1, 3, 1, 2, 3, 5, 4, 7, 6, 5, 7];
        let before = indices.clone();
        rejoin_split_vertices(&positions, &mut indices);
        assert_eq!(indices, before);
    }

    #[test]
    fn a_triangle_doubled_back_to_back_and_a_third_triangle_on_an_edge_are_joined_again() {
        // A triangle and its back (vertices 3–5 copies of 0–2), as a re-meshed file's sliver pocket.
        let positions = flat(&[
            [0., 0., 0.],
            [1., 0., 0.],
            [0., 1., 0.],
            [0., 0., 0.],
            [1., 0., 0.],
            [0., 1., 0.],
        ]);
        let mut indices = vec![0, 1, 2, 3, 5, 4];
        rejoin_split_vertices(&positions, &mut indices);
        assert_eq!(indices, vec![0, 1, 2, 0, 2, 1]);
        // Three triangles on the edge 0–1 (a fin), the third with copies 5, 6 of its edge.
        let positions = flat(&[
            [0., 0., 0.],
            [1., 0., 0.],
            [0.5, 1., 0.],
            [0.5, -1., 0.],
            [0.5, 0., 1.],
            [0., 0., 0.],
            [1., 0., 0.],
        ]);
        let mut indices = vec![0, 1, 2, 1, 0, 3, 5, 6, 4];
        rejoin_split_vertices(&positions, &mut indices);
        assert_eq!(indices, vec![0, 1, 2, 1, 0, 3, 0, 1, 4]);
    }
}
