// The 3-D scene: lit instanced meshes (cylinders, spheres) and screen-space-wide line segments
// (grid, paths), all depth tested.
//
// Vertex attributes, instancing and one uniform buffer only, so this runs on WebGL2.

struct Globals {
    clip_from_world: mat4x4<f32>,
    // xyz: unit vector towards the light (world); w: ambient share of the lighting.
    light: vec4<f32>,
    // x, y: viewport size in px; z: 1 when the target is not sRGB (encode here); w: unused.
    viewport: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

// Linear to sRGB when the target does not do it.
fn encode(c: vec3<f32>) -> vec3<f32> {
    if (globals.viewport.z < 0.5) {
        return c;
    }
    let lo = c * 12.92;
    let hi = 1.055 * pow(max(c, vec3<f32>(0.0)), vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) color: vec4<f32>,
};

// Unit meshes (a cylinder of radius 1 from z = 0 to 1, a sphere of radius 1) placed by a
// per-instance `world_from_unit`. Its scale is uniform across the cylinder's axis, so the
// transformed normals only need normalising.
@vertex
fn vs_mesh(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    @location(6) color: vec4<f32>,
) -> MeshOut {
    let world_from_unit = mat4x4<f32>(m0, m1, m2, m3);
    var out: MeshOut;
    out.clip = globals.clip_from_world * (world_from_unit * vec4<f32>(position, 1.0));
    out.normal = (world_from_unit * vec4<f32>(normal, 0.0)).xyz;
    out.color = color;
    return out;
}

// The unit meshes, lit.
@fragment
fn fs_mesh(in: MeshOut) -> @location(0) vec4<f32> {
    return shade(normalize(in.normal), in.color);
}

// Lambert with an ambient term for the unit normal `n`; premultiplied alpha out.
fn shade(n: vec3<f32>, color: vec4<f32>) -> vec4<f32> {
    let lambert = max(dot(n, globals.light.xyz), 0.0);
    let ambient = globals.light.w;
    let rgb = color.rgb * (ambient + (1.0 - ambient) * lambert);
    let a = color.a;
    return vec4<f32>(encode(rgb) * a, a);
}

// Triangle meshes read from files (STL), placed by `world_from_mesh` (any scale, a mirror
// included). A vertex's normal is its triangle's, `cross(b - a, c - a)` in the file's frame;
// the cofactor matrix of the placement (`det · M⁻ᵀ`) carries it to the world's triangle's
// own, whatever the scale, so it agrees with the winding the rasteriser sees. Files do not all
// wind their triangles alike, so both sides are lit (`fs_two_sided`).
@vertex
fn vs_file_mesh(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    @location(6) color: vec4<f32>,
) -> MeshOut {
    let world_from_mesh = mat4x4<f32>(m0, m1, m2, m3);
    let cofactor = mat3x3<f32>(
        cross(m1.xyz, m2.xyz),
        cross(m2.xyz, m0.xyz),
        cross(m0.xyz, m1.xyz),
    );
    var out: MeshOut;
    out.clip = globals.clip_from_world * (world_from_mesh * vec4<f32>(position, 1.0));
    out.normal = cofactor * normal;
    out.color = color;
    return out;
}

// `fs_mesh` with the normal of the side seen.
@fragment
fn fs_two_sided(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    return shade(select(-n, n, front), in.color);
}

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    // x: signed distance from the line's centre in px; y: half width in px.
    @location(1) across: vec2<f32>,
};

// One instance per segment `a`–`b`, a quad expanded in pixels around its projection (square
// caps); each end is first moved along the segment onto the near plane when behind it.
@vertex
fn vs_line(
    @builtin(vertex_index) vi: u32,
    @location(0) a: vec4<f32>,
    @location(1) b: vec4<f32>,
    @location(2) color: vec4<f32>,
) -> LineOut {
    var out: LineOut;
    out.color = color;
    var ca = globals.clip_from_world * vec4<f32>(a.xyz, 1.0);
    var cb = globals.clip_from_world * vec4<f32>(b.xyz, 1.0);
    if (ca.z < 0.0 && cb.z < 0.0) {
        // Wholly behind the near plane: a degenerate quad outside the view.
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
        out.across = vec2<f32>(0.0, 0.0);
        return out;
    }
    if (ca.z < 0.0) {
        ca = mix(ca, cb, ca.z / (ca.z - cb.z));
    }
    if (cb.z < 0.0) {
        cb = mix(cb, ca, cb.z / (cb.z - ca.z));
    }
    let half_vp = 0.5 * globals.viewport.xy;
    let sa = ca.xy / ca.w * half_vp;
    let sb = cb.xy / cb.w * half_vp;
    let d = sb - sa;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if (len > 1e-6) {
        dir = d / len;
    }
    let n = vec2<f32>(-dir.y, dir.x);
    let hw = a.w;
    let ext = hw + 1.0;
    let at_b = vi >= 2u;
    let side = select(-1.0, 1.0, (vi & 1u) == 1u);
    let along = select(-hw, hw, at_b);
    let offset_px = n * side * ext + dir * along;
    let c = select(ca, cb, at_b);
    out.clip = vec4<f32>(c.xy + offset_px / half_vp * c.w, c.z, c.w);
    out.across = vec2<f32>(side * ext, hw);
    return out;
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    let coverage = clamp(in.across.y + 0.5 - abs(in.across.x), 0.0, 1.0);
    let a = in.color.a * coverage;
    return vec4<f32>(encode(in.color.rgb) * a, a);
}
