// Signed-distance shapes in pixel space: capsules (a disc is a capsule with a == b) with an
// optional outline, and axis-aligned filled rectangles (grid lines, markers, bands).
//
// One instance per shape, expanded to a quad in the vertex shader; vertex attributes and a
// uniform only, so this runs on WebGL2.

struct Draw {
    scale_offset: vec4<f32>,
    color: vec4<f32>,
    // x, y: viewport size in px.
    params: vec4<f32>,
    extra: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Draw;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) px: vec2<f32>,
    @location(1) a: vec2<f32>,
    @location(2) b: vec2<f32>,
    // x: radius px, y: outline width px, z: kind (0 capsule, 1 rectangle).
    @location(3) shape: vec4<f32>,
    @location(4) fill: vec4<f32>,
    @location(5) outline: vec4<f32>,
};

@vertex
fn vs_main(
    @builtin(vertex_index) vi: u32,
    @location(0) a: vec2<f32>,
    @location(1) b: vec2<f32>,
    @location(2) shape: vec4<f32>,
    @location(3) fill: vec4<f32>,
    @location(4) outline: vec4<f32>,
) -> VsOut {
    var px: vec2<f32>;
    if (shape.z > 0.5) {
        // Rectangle [a, b], widened by the 1 px fringe.
        let lo = min(a, b) - vec2<f32>(1.0, 1.0);
        let hi = max(a, b) + vec2<f32>(1.0, 1.0);
        px = vec2<f32>(select(lo.x, hi.x, vi >= 2u), select(lo.y, hi.y, (vi & 1u) == 1u));
    } else {
        let r = shape.x + 1.0;
        let d = b - a;
        let len = length(d);
        var dir = vec2<f32>(1.0, 0.0);
        if (len > 1e-6) {
            dir = d / len;
        }
        let n = vec2<f32>(-dir.y, dir.x);
        let along = select(-r, len + r, vi >= 2u);
        let side = select(-r, r, (vi & 1u) == 1u);
        px = a + dir * along + n * side;
    }

    var out: VsOut;
    let vp = u.params.xy;
    out.clip = vec4<f32>(px.x / vp.x * 2.0 - 1.0, 1.0 - px.y / vp.y * 2.0, 0.0, 1.0);
    out.px = px;
    out.a = a;
    out.b = b;
    out.shape = shape;
    out.fill = fill;
    out.outline = outline;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    var d: f32;
    if (in.shape.z > 0.5) {
        let lo = min(in.a, in.b);
        let hi = max(in.a, in.b);
        let q = max(lo - in.px, in.px - hi);
        d = max(q.x, q.y);
    } else {
        let pa = in.px - in.a;
        let ba = in.b - in.a;
        let h = clamp(dot(pa, ba) / max(dot(ba, ba), 1e-12), 0.0, 1.0);
        d = length(pa - ba * h) - in.shape.x;
    }
    // Coverage of the whole shape and of its interior inside the outline.
    let total = clamp(0.5 - d, 0.0, 1.0);
    let inner = clamp(0.5 - (d + in.shape.y), 0.0, 1.0);
    let fill = vec4<f32>(in.fill.rgb * in.fill.a, in.fill.a) * inner;
    let ring = vec4<f32>(in.outline.rgb * in.outline.a, in.outline.a) * (total - inner);
    return fill + ring;
}
