// Area lights: a sphere, a disk and a rectangle whose surfaces emit
// uniformly (Lambertian emitters; the disk and the rectangle from their
// front side only). `color` is what a point light of the same intensity
// towards the front (for the sphere, in any direction) gives at distance
// r0: far away, each equals a point light at its centre — the disk and the
// rectangle times cos θ, θ between their normal and the way to p.
//
// Every evaluation approximates one definition: the light is the limit of
// point lights over its surface, an element dA carrying
// color · cos θ⁺ · dA / A⊥ (A⊥ = the area seen head-on: π R² for the
// sphere and the disk, 4 |half_u × half_v| for the rectangle), each
// element falling off with its own distance. glaze-reference integrates
// exactly that (docs/lights.md).
//
// One file, because its helpers are shared and every template file is
// validated on its own.

struct SphereLight {
    position: vec3<f32>,
    radius: f32,
    color: vec3<f32>,
    r0: f32,
}

struct DiskLight {
    position: vec3<f32>,
    radius: f32,
    normal: vec3<f32>,
    r0: f32,
    color: vec3<f32>,
}

// A rectangle: centre `position`, corners position ± half_u ± half_v; its
// front is the side of half_u × half_v.
struct RectLight {
    position: vec3<f32>,
    r0: f32,
    half_u: vec3<f32>,
    half_v: vec3<f32>,
    color: vec3<f32>,
}

const AREA_PI: f32 = 3.14159265358979;

// Unit vector from p towards q; zero when p is on q.
fn area_towards(q: vec3<f32>, p: vec3<f32>) -> vec3<f32> {
    let d = q - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}

// A unit vector, or zero for a zero vector (a degenerate normal).
fn area_unit(a: vec3<f32>) -> vec3<f32> {
    let r2 = dot(a, a);
    return select(vec3<f32>(0.0), a * inverseSqrt(r2), r2 > 1e-30);
}

// cos θ⁺ of an emitter at q with unit normal nl towards p (zero behind it,
// and for a zero normal).
fn area_facing(nl: vec3<f32>, q: vec3<f32>, p: vec3<f32>) -> f32 {
    return max(dot(nl, area_towards(p, q)), 0.0);
}

// Sample j of a stratified grid of `count` cells over the unit square:
// ceil(√count) columns, as many rows as needed (exactly stratified when
// count is a square).
fn area_cell(j: u32, count: u32) -> vec2<f32> {
    let cols = max(u32(ceil(sqrt(f32(count)) - 1e-3)), 1u);
    let rows = (count + cols - 1u) / cols;
    return vec2<f32>((f32(j % cols) + 0.5) / f32(cols), (f32(j / cols) + 0.5) / f32(rows));
}

// Two unit vectors completing the unit vector a to a right-handed frame
// (Duff et al. 2017, "Building an orthonormal basis, revisited").
fn area_tangent(a: vec3<f32>) -> vec3<f32> {
    let s = select(-1.0, 1.0, a.z >= 0.0);
    let k = -1.0 / (s + a.z);
    return vec3<f32>(1.0 + s * a.x * a.x * k, s * a.x * a.y * k, -s * a.x);
}

fn area_bitangent(a: vec3<f32>) -> vec3<f32> {
    let s = select(-1.0, 1.0, a.z >= 0.0);
    let k = -1.0 / (s + a.z);
    return vec3<f32>(a.x * a.y * k, s + a.y * a.y * k, -a.y);
}

// The largest |component| of a.
fn area_max_abs(a: vec3<f32>) -> f32 {
    return max(abs(a.x), max(abs(a.y), abs(a.z)));
}

// One edge's share of a polygon's vector irradiance (Lambert 1760; Baum,
// Rushmeier and Winget 1989): ½ θ û, θ the angle the edge o+va → o+vb
// subtends at the origin (the receiver), û the unit normal of the plane
// through the origin and the edge; o is the polygon's centre from the
// receiver, va and vb corners about it. The products are expanded —
// (o + va) × (o + vb) = o × (vb − va) + va × vb — so that a polygon far
// smaller than its distance keeps its shape: forming o + va first rounds
// the corners to o's f32 spacing, and the cross product of two nearly
// equal unit vectors cancels (a disk of radius 1e-6 at 1 came out 75,000×
// too bright). Everything is scaled by its largest component first, so
// nothing overflows; atan2 is scale-free and keeps small angles exact.
fn area_edge(o: vec3<f32>, va: vec3<f32>, vb: vec3<f32>) -> vec3<f32> {
    let k = 1.0 / max(max(area_max_abs(o), max(area_max_abs(va), area_max_abs(vb))), 1e-30);
    let os = o * k;
    let a = va * k;
    let b = vb * k;
    let c = cross(os, b - a) + cross(a, b);
    let d = dot(os, os) + dot(os, a + b) + dot(a, b);
    let s = length(c);
    return select(vec3<f32>(0.0), 0.5 * atan2(s, d) / s * c, s > 1e-30);
}

// Below this size-to-distance ratio a disk or a rectangle is evaluated as
// its representative point: the point's error there, about (size /
// distance)², is below 2e-5, while the f32 error of the polygon sum —
// its edges' terms, each about size / distance, cancel to a total about
// (size / distance)² — grows as 6e-8 · distance / size. The two meet
// near 4e-3.
const AREA_POINT_RATIO: f32 = 4e-3;

// As glaze's inverse-square falloff: (r0 / r)², r at least 1e-4.
const AREA_R_FLOOR: f32 = 1e-4;

// The vector irradiance of a point light at distance d in direction l,
// times the emitter's cos θ⁺: the limit of a small polygon's.
fn area_point_vector(l: vec3<f32>, d: f32, r0: f32, cos_e: f32) -> vec3<f32> {
    let q = r0 / max(d, AREA_R_FLOOR);
    return l * (q * q * cos_e);
}

// --- sphere ---------------------------------------------------------------

// sin and cos of the half-angle of the cone the sphere subtends from p;
// the cos from sin² / (1 + cos) so that a small light keeps its size.
fn sphere_sin_cos(light: SphereLight, p: vec3<f32>) -> vec2<f32> {
    let d = length(light.position - p);
    let sin_a = min(light.radius / max(d, 1e-30), 1.0);
    return vec2<f32>(sin_a, sqrt(max(1.0 - sin_a * sin_a, 0.0)));
}

// Representative point: the centre. For a receiver that sees the whole
// sphere above its horizon the irradiance is exactly a point light's at
// the centre (Snyder 1996; Karis 2013 uses it for the diffuse term), so
// only a sphere cut by the horizon is approximated. Inside the sphere
// nothing arrives: it emits outwards.
fn sphere_l(light: SphereLight, p: vec3<f32>) -> vec3<f32> {
    let inside = length(light.position - p) < light.radius;
    return select(area_towards(light.position, p), vec3<f32>(0.0), inside);
}

fn sphere_distance(light: SphereLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}

// Sampled: directions stratified uniformly over the cone the sphere
// subtends (solid-angle sampling), each sample q where its direction meets
// the sphere. With sphere_weight each carries color · Ω / (π R²) · r² of
// the solid angle, so under the inverse-square law every sample is worth
// the same and no sample is wasted on the far side.
fn sphere_sample(light: SphereLight, p: vec3<f32>, j: u32, count: u32) -> vec3<f32> {
    let cell = area_cell(j, count);
    let to_c = light.position - p;
    let d = length(to_c);
    let axis = select(vec3<f32>(0.0, 0.0, 1.0), to_c / d, d > 1e-30);
    let sc = sphere_sin_cos(light, p);
    let one_minus_cos = sc.x * sc.x / (1.0 + sc.y);
    let cos_t = 1.0 - cell.x * one_minus_cos;
    let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    let phi = 2.0 * AREA_PI * cell.y;
    let dir = cos_t * axis
        + sin_t * (cos(phi) * area_tangent(axis) + sin(phi) * area_bitangent(axis));
    // The nearer meeting with the sphere (p outside it).
    let tc = dot(to_c, dir);
    let h = light.radius * light.radius - (d * d - tc * tc);
    let t = tc - sqrt(max(h, 0.0));
    return p + max(t, 0.0) * dir;
}

// Ω / (π R²) · |q − p|², Ω = 2π (1 − cos α) the cone's solid angle,
// written as 2 / ((1 + cos α) d²) so that R → 0 gives 1 (a point light).
fn sphere_weight(light: SphereLight, p: vec3<f32>, q: vec3<f32>) -> f32 {
    let d = length(light.position - p);
    let sc = sphere_sin_cos(light, p);
    let r2 = dot(q - p, q - p);
    let w = r2 * 2.0 / ((1.0 + sc.y) * max(d * d, 1e-30));
    return select(w, 0.0, d < light.radius);
}

// --- disk -----------------------------------------------------------------

fn disk_l(light: DiskLight, p: vec3<f32>) -> vec3<f32> {
    return area_towards(light.position, p);
}

fn disk_distance(light: DiskLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}

// Representative point: the centre, as a point light with the emitter's
// cos θ⁺: exact far away; near a large disk too dark off its axis and
// too bright beneath it (docs/lights.md).
fn disk_scale(light: DiskLight, p: vec3<f32>) -> f32 {
    return area_facing(area_unit(light.normal), light.position, p);
}

// Sampled: points stratified uniformly over the disk's area (r = R √u).
fn disk_sample(light: DiskLight, j: u32, count: u32) -> vec3<f32> {
    let cell = area_cell(j, count);
    let nl = area_unit(light.normal);
    let axis = select(vec3<f32>(0.0, 0.0, 1.0), nl, dot(nl, nl) > 0.5);
    let r = light.radius * sqrt(cell.x);
    let phi = 2.0 * AREA_PI * cell.y;
    return light.position
        + r * (cos(phi) * area_tangent(axis) + sin(phi) * area_bitangent(axis));
}

fn disk_weight(light: DiskLight, p: vec3<f32>, q: vec3<f32>) -> f32 {
    return area_facing(area_unit(light.normal), q, p);
}

// Closed form: the disk as the regular 16-gon of the same area (radius
// R √(2π / (16 sin(2π/16)))), its vector irradiance exact for that
// polygon. Like every vector form factor it ignores the receiver's
// horizon: a disk the horizon cuts is too dark.
fn disk_polygon(light: DiskLight, p: vec3<f32>) -> vec3<f32> {
    let o = light.position - p;
    let dist = length(o);
    // Both paths computed and one selected: lavapipe (Mesa 25) crashed
    // compiling an early return from these functions.
    let point = light.radius < AREA_POINT_RATIO * dist;
    let nl = area_unit(light.normal);
    let axis = select(vec3<f32>(0.0, 0.0, 1.0), nl, dot(nl, nl) > 0.5);
    let t = area_tangent(axis);
    let b = area_bitangent(axis);
    // sqrt(2π / (16 sin(2π/16))): the 16-gon of the disk's area.
    let rp = light.radius * 1.0130015562559769;
    var f = vec3<f32>(0.0);
    if !point {
        var a = rp * t;
        for (var i = 1u; i <= 16u; i += 1u) {
            let phi = 2.0 * AREA_PI * f32(i) / 16.0;
            let c = rp * (cos(phi) * t + sin(phi) * b);
            f += area_edge(o, a, c);
            a = c;
        }
    }
    let front = dot(-o, nl) > 0.0;
    let scale = light.r0 * light.r0 / max(AREA_PI * light.radius * light.radius, 1e-30);
    // Counter-clockwise about the normal, seen from the front: the sum
    // points away from the polygon.
    let polygon = select(vec3<f32>(0.0), -scale * f, front);
    return select(
        polygon,
        area_point_vector(disk_l(light, p), dist, light.r0, disk_scale(light, p)),
        point
    );
}

// --- rectangle ------------------------------------------------------------

fn rect_normal(light: RectLight) -> vec3<f32> {
    return area_unit(cross(light.half_u, light.half_v));
}

fn rect_l(light: RectLight, p: vec3<f32>) -> vec3<f32> {
    return area_towards(light.position, p);
}

fn rect_distance(light: RectLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}

// Representative point: the centre with the emitter's cos θ⁺. A
// rectangle of zero area has no normal and emits nothing.
fn rect_scale(light: RectLight, p: vec3<f32>) -> f32 {
    return area_facing(rect_normal(light), light.position, p);
}

// Sampled: points stratified uniformly over the rectangle.
fn rect_sample(light: RectLight, j: u32, count: u32) -> vec3<f32> {
    let cell = area_cell(j, count);
    return light.position + (2.0 * cell.x - 1.0) * light.half_u + (2.0 * cell.y - 1.0) * light.half_v;
}

fn rect_weight(light: RectLight, p: vec3<f32>, q: vec3<f32>) -> f32 {
    return area_facing(rect_normal(light), q, p);
}

// Closed form: the rectangle's vector irradiance, exact (Lambert's
// polygon formula) when the rectangle lies above the receiver's horizon.
fn rect_polygon(light: RectLight, p: vec3<f32>) -> vec3<f32> {
    let o = light.position - p;
    let dist = length(o);
    let half_diagonal = sqrt(dot(light.half_u, light.half_u) + dot(light.half_v, light.half_v));
    let c0 = -light.half_u - light.half_v;
    let c1 = light.half_u - light.half_v;
    let c2 = light.half_u + light.half_v;
    let c3 = -light.half_u + light.half_v;
    let f = area_edge(o, c0, c1) + area_edge(o, c1, c2) + area_edge(o, c2, c3) + area_edge(o, c3, c0);
    let nl = rect_normal(light);
    let area = 4.0 * length(cross(light.half_u, light.half_v));
    let front = dot(-o, nl) > 0.0;
    let polygon = select(vec3<f32>(0.0), -light.r0 * light.r0 / max(area, 1e-30) * f, front);
    return select(
        polygon,
        area_point_vector(rect_l(light, p), dist, light.r0, rect_scale(light, p)),
        half_diagonal < AREA_POINT_RATIO * dist
    );
}
