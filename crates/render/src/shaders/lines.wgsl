// Anti-aliased line segments, one instance per segment.
//
// The same vertex buffer is bound twice: slot 0 at point i, slot 1 at point i + 1 (both with
// instance step mode), so instance i draws the segment p[i] -> p[i + 1]. Each instance is a
// 4-vertex triangle strip, a quad around the segment widened by half the line width plus a 1 px
// anti-aliasing fringe. The fragment shader takes the distance to the segment, which gives round
// caps and therefore round joins between consecutive segments.
//
// Only vertex attributes and a uniform buffer are used (no storage buffers), so this runs on
// WebGL2.

struct Draw {
    // Trace-local (or pixel) coordinates to pixels: px = p * scale_offset.xy + scale_offset.zw.
    scale_offset: vec4<f32>,
    // Straight (non-premultiplied) colour in the target's colour space.
    color: vec4<f32>,
    // x, y: viewport size in px; z: half line width in px; w: dash length in px (0 = solid).
    params: vec4<f32>,
    // x: coverage scale (line widths below 1 px are drawn 1 px wide and fainter).
    extra: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Draw;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    // Fragment position in viewport pixels (y down), independent of the viewport's origin.
    @location(0) px: vec2<f32>,
    @location(1) a: vec2<f32>,
    @location(2) b: vec2<f32>,
    // Distance along the polyline (px) at a and b, for dashes.
    @location(3) dist: vec2<f32>,
};

fn clip_from_px(px: vec2<f32>) -> vec4<f32> {
    let vp = u.params.xy;
    return vec4<f32>(px.x / vp.x * 2.0 - 1.0, 1.0 - px.y / vp.y * 2.0, 0.0, 1.0);
}

fn segment_vertex(vi: u32, a: vec2<f32>, b: vec2<f32>, dist: vec2<f32>) -> VsOut {
    let r = u.params.z + 1.0;
    let d = b - a;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if (len > 1e-6) {
        dir = d / len;
    }
    let n = vec2<f32>(-dir.y, dir.x);
    let along = select(-r, len + r, vi >= 2u);
    let side = select(-r, r, (vi & 1u) == 1u);
    let px = a + dir * along + n * side;

    var out: VsOut;
    out.clip = clip_from_px(px);
    out.px = px;
    out.a = a;
    out.b = b;
    out.dist = dist;
    return out;
}

// GPU-resident traces: points in trace-local coordinates, mapped to pixels by the uniform.
@vertex
fn vs_trace(
    @builtin(vertex_index) vi: u32,
    @location(0) p0: vec2<f32>,
    @location(1) p1: vec2<f32>,
) -> VsOut {
    let a = p0 * u.scale_offset.xy + u.scale_offset.zw;
    let b = p1 * u.scale_offset.xy + u.scale_offset.zw;
    return segment_vertex(vi, a, b, vec2<f32>(0.0, 0.0));
}

// Immediate polylines: points already in pixels; z is the distance along the polyline.
@vertex
fn vs_polyline(
    @builtin(vertex_index) vi: u32,
    @location(0) p0: vec3<f32>,
    @location(1) p1: vec3<f32>,
) -> VsOut {
    let a = p0.xy * u.scale_offset.xy + u.scale_offset.zw;
    let b = p1.xy * u.scale_offset.xy + u.scale_offset.zw;
    return segment_vertex(vi, a, b, vec2<f32>(p0.z, p1.z));
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let pa = in.px - in.a;
    let ba = in.b - in.a;
    let h = clamp(dot(pa, ba) / max(dot(ba, ba), 1e-12), 0.0, 1.0);
    let d = length(pa - ba * h);
    var coverage = clamp(u.params.z + 0.5 - d, 0.0, 1.0);

    let dash = u.params.w;
    if (dash > 0.0) {
        // On for [0, dash), off for [dash, 2 dash), with a 1 px soft edge.
        let s = mix(in.dist.x, in.dist.y, h);
        let phase = s - floor(s / (2.0 * dash)) * (2.0 * dash);
        let inside = min(phase, dash - phase);
        coverage = coverage * clamp(inside + 0.5, 0.0, 1.0);
    }

    let alpha = u.color.a * coverage * u.extra.x;
    return vec4<f32>(u.color.rgb * alpha, alpha);
}
