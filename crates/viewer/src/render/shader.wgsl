// The 3D view's shaders: shaded triangles, thin lines (grid), instanced
// wireframe boxes, and screen-space wide lines (paths, markers, contacts).

struct Frame {
    clip_from_world: mat4x4<f32>,
    // Eye position (xyz).
    eye: vec4<f32>,
    // Unit vector towards the light (xyz).
    light: vec4<f32>,
    // Viewport width and height in pixels (xy).
    viewport: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

struct Flat {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

struct Lit {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_mesh(@location(0) position: vec3<f32>, @location(1) color: vec4<f32>) -> Lit {
    var out: Lit;
    out.clip = frame.clip_from_world * vec4<f32>(position, 1.0);
    out.world = position;
    out.color = color;
    return out;
}

// One directional light, two-sided: the face normal comes from screen
// derivatives and is turned towards the eye.
@fragment
fn fs_mesh(in: Lit) -> @location(0) vec4<f32> {
    let raw = cross(dpdx(in.world), dpdy(in.world));
    var shade = 0.6;
    let len = length(raw);
    if (len > 0.0) {
        var n = raw / len;
        if (dot(n, frame.eye.xyz - in.world) < 0.0) {
            n = -n;
        }
        shade = 0.35 + 0.65 * max(dot(n, frame.light.xyz), 0.0);
    }
    return vec4<f32>(in.color.rgb * shade, 1.0);
}

@vertex
fn vs_line(@location(0) position: vec3<f32>, @location(1) color: vec4<f32>) -> Flat {
    var out: Flat;
    out.clip = frame.clip_from_world * vec4<f32>(position, 1.0);
    out.color = color;
    return out;
}

@fragment
fn fs_flat(in: Flat) -> @location(0) vec4<f32> {
    return in.color;
}

// 12 edges of a box as a line list: corner c has x = bit 0, y = bit 1,
// z = bit 2.
@vertex
fn vs_box(
    @builtin(vertex_index) vi: u32,
    @location(0) min_corner: vec3<f32>,
    @location(1) color: vec4<f32>,
    @location(2) size: vec3<f32>,
) -> Flat {
    var edges = array<u32, 24>(
        0u, 1u, 2u, 3u, 4u, 5u, 6u, 7u,
        0u, 2u, 1u, 3u, 4u, 6u, 5u, 7u,
        0u, 4u, 1u, 5u, 2u, 6u, 3u, 7u,
    );
    let c = edges[vi];
    let unit = vec3<f32>(f32(c & 1u), f32((c >> 1u) & 1u), f32((c >> 2u) & 1u));
    var out: Flat;
    out.clip = frame.clip_from_world * vec4<f32>(min_corner + unit * size, 1.0);
    out.color = color;
    return out;
}

// A segment as a screen-space quad `width` pixels wide with square caps
// (half a width beyond each end), clipped to the near plane first.
fn wide(vi: u32, a: vec3<f32>, width: f32, b: vec3<f32>) -> vec4<f32> {
    var ca = frame.clip_from_world * vec4<f32>(a, 1.0);
    var cb = frame.clip_from_world * vec4<f32>(b, 1.0);
    if (ca.z < 0.0 && cb.z < 0.0) {
        return vec4<f32>(0.0, 0.0, -1.0, 1.0);
    }
    if (ca.z < 0.0) {
        ca = mix(ca, cb, ca.z / (ca.z - cb.z));
    } else if (cb.z < 0.0) {
        cb = mix(cb, ca, cb.z / (cb.z - ca.z));
    }
    let half_vp = frame.viewport.xy * 0.5;
    let sa = ca.xy / ca.w * half_vp;
    let sb = cb.xy / cb.w * half_vp;
    let d = sb - sa;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if (len > 1e-6) {
        dir = d / len;
    }
    let normal = vec2<f32>(-dir.y, dir.x);
    var corners = array<u32, 6>(0u, 1u, 2u, 2u, 1u, 3u);
    let k = corners[vi];
    let at_b = k >= 2u;
    let side = select(-1.0, 1.0, (k & 1u) == 1u);
    let along = select(-1.0, 1.0, at_b);
    var c = select(ca, cb, at_b);
    let offset = (normal * side + dir * along) * (width * 0.5) / half_vp;
    c.x = c.x + offset.x * c.w;
    c.y = c.y + offset.y * c.w;
    return c;
}

@vertex
fn vs_wide(
    @builtin(vertex_index) vi: u32,
    @location(0) a: vec3<f32>,
    @location(1) width: f32,
    @location(2) b: vec3<f32>,
    @location(3) color: vec4<f32>,
) -> Flat {
    var out: Flat;
    out.clip = wide(vi, a, width, b);
    out.color = color;
    return out;
}

// As vs_wide, pulled a little towards the eye so that lines lying on a
// surface (contacts) win the depth test against it.
@vertex
fn vs_wide_pulled(
    @builtin(vertex_index) vi: u32,
    @location(0) a: vec3<f32>,
    @location(1) width: f32,
    @location(2) b: vec3<f32>,
    @location(3) color: vec4<f32>,
) -> Flat {
    var out: Flat;
    var c = wide(vi, a, width, b);
    c.z = max(c.z - 2e-4 * c.w, 0.0);
    out.clip = c;
    out.color = color;
    return out;
}
