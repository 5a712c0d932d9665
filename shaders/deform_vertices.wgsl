// deform_vertices: the paper's eq. 4 in the linear form, V_k = ΔV_k + Σ_j w_kj·P_j, one invocation per vertex.
// CPU twin: hypoface_core::deform_vertices (same bindings in the same order, same structs).
// Unbound vertices (patch == NO_PATCH) keep their rest position, or follow rigid transform g − 1 of their
// rigid group g ≥ 1 (stored in first_weight): lower teeth and tongue with the jaw, eyeballs with the eye FAPs.
// Coordinates: MPEG-4 model space (x = the face's left, y up, z out of the face).

struct DeformParams {
    vertex_start: u32,   // global index of this chunk's first vertex
    vertex_count: u32,   // vertices in this chunk
    weight_base: u32,    // global index of weights[0] in this chunk's binding
    rigid_count: u32,    // rigid transforms bound
}

struct BindingRecord {
    residual: vec3<f32>,
    patch_id: u32,       // `patch` in Rust (a reserved word in WGSL)
    u: f32,
    v: f32,
    first_weight: u32,
    weight_count: u32,
}

struct WeightEntry {
    point: u32,
    weight: f32,
}

const NO_PATCH: u32 = 0xffffffffu;
const WORKGROUP: u32 = 256u;

@group(0) @binding(0) var<uniform> params: DeformParams;
@group(0) @binding(1) var<storage, read> records: array<BindingRecord>;
@group(0) @binding(2) var<storage, read> weights: array<WeightEntry>;
@group(0) @binding(3) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> rigid: array<mat4x4<f32>>;
@group(0) @binding(5) var<storage, read_write> positions: array<f32>;

@compute @workgroup_size(256)
fn deform_vertices(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = gid.x + gid.y * groups.x * WORKGROUP;
    if (i >= params.vertex_count) {
        return;
    }
    let r = records[i];
    var p = r.residual;
    if (r.patch_id == NO_PATCH) {
        let g = r.first_weight;
        if (g > 0u && g <= params.rigid_count) {
            p = (rigid[g - 1u] * vec4<f32>(p, 1.0)).xyz;
        }
    } else {
        let first = r.first_weight - params.weight_base;
        for (var k = 0u; k < r.weight_count; k++) {
            let w = weights[first + k];
            p += points[w.point].xyz * w.weight;
        }
    }
    let o = (params.vertex_start + i) * 3u;
    positions[o] = p.x;
    positions[o + 1u] = p.y;
    positions[o + 2u] = p.z;
}
