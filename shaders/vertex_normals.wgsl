// vertex_normals: per-vertex normals of the deformed mesh, the area-weighted sum of the faces around each vertex,
// written with the position into the vertex buffer the renderer draws from (STORAGE | VERTEX, no readback).
// CPU twin: hypoface_core::vertex_normals.

struct NormalParams {
    vertex_start: u32,   // global index of this chunk's first vertex
    vertex_count: u32,   // vertices in this chunk
    pair_base: u32,      // global index of ring_pairs[0] in this chunk's binding
    _pad: u32,
}

struct MeshVertex {
    position: array<f32, 3>,
    normal: array<f32, 3>,
}

const WORKGROUP: u32 = 256u;

@group(0) @binding(0) var<uniform> params: NormalParams;
@group(0) @binding(1) var<storage, read> positions: array<f32>;
@group(0) @binding(2) var<storage, read> ring_offsets: array<u32>;
@group(0) @binding(3) var<storage, read> ring_pairs: array<vec2<u32>>;
@group(0) @binding(4) var<storage, read_write> vertices: array<MeshVertex>;

fn position(v: u32) -> vec3<f32> {
    let o = v * 3u;
    return vec3<f32>(positions[o], positions[o + 1u], positions[o + 2u]);
}

@compute @workgroup_size(256)
fn vertex_normals(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = gid.x + gid.y * groups.x * WORKGROUP;
    if (i >= params.vertex_count) {
        return;
    }
    let v = params.vertex_start + i;
    let p = position(v);
    var n = vec3<f32>(0.0);
    let a = ring_offsets[i] - params.pair_base;
    let b = ring_offsets[i + 1u] - params.pair_base;
    for (var k = a; k < b; k++) {
        let pair = ring_pairs[k];
        n += cross(position(pair.x) - p, position(pair.y) - p);
    }
    let len = length(n);
    if (len > 0.0) {
        n = n / len;
    }
    var out: MeshVertex;
    out.position = array<f32, 3>(p.x, p.y, p.z);
    out.normal = array<f32, 3>(n.x, n.y, n.z);
    vertices[i] = out;
}
