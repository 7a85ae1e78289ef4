//! Screen-space geometry of a frame, with no wgpu in it: where an object lies on screen
//! ([`Cover`]), the built-in sphere's silhouette ([`sphere_hull`]) and that silhouette
//! grown by a sample's reach ([`grown_hull`]), the sky's triangles that leave out the
//! inside of a sphere ([`sky_ring`]), and the rectangle a layered frame's object is drawn
//! in ([`layer_rect`], [`onto_rect`]). The frame plan ([`super::plan`]) decides from these
//! which optional steps a frame takes.

use super::hull::{convex_hull, drop_interior};
use glam::{Mat4, Vec3};

/// Sides of the polygon the sky leaves out inside a sphere's silhouette ([`sky_ring`]).
pub const RING_SIDES: usize = 32;

/// Vertices of the sky's triangles around that polygon.
pub const RING_VERTICES: usize = RING_SIDES * 6;

/// Vertices of the built-in sphere's mesh (`Mesh::uv_sphere(64, 32)`): its silhouette has
/// fewer, and a triangulation of it fewer than three indices a vertex.
pub const SPHERE_VERTICES: usize = 65 * 33;

/// Layer sizes are rounded up to this many pixels, so that an object moving or turning
/// does not make new textures every frame.
pub const LAYER_STEP: u32 = 64;

/// Where an object lies on screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cover {
    /// Its bounds reach behind the eye: no rectangle bounds it.
    Unbounded,
    /// Wholly outside the picture.
    Offscreen,
    /// Within these pixels: left, top, right, bottom (exclusive), clamped to the picture.
    Rect([u32; 4]),
}

/// The pixels an object with local `bounds` can cover, through `clip_from_local`. The
/// object lies in the convex hull of its bounding box's corners, and while every corner
/// is in front of the eye, the projection of that hull is the hull of the projected
/// corners, so their pixel bounds (grown by a pixel for the samples at the edges) hold it.
pub fn screen_cover(clip_from_local: Mat4, bounds: (Vec3, Vec3), size: (u32, u32)) -> Cover {
    let (lo, hi) = bounds;
    let (w, h) = (size.0 as f32, size.1 as f32);
    let (mut min, mut max) = (glam::Vec2::splat(f32::INFINITY), glam::Vec2::splat(f32::NEG_INFINITY));
    for i in 0..8 {
        let corner = Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let c = clip_from_local * corner.extend(1.0);
        if !(c.w > 1e-6 && c.is_finite()) {
            return Cover::Unbounded;
        }
        // NDC to pixels, y down.
        let p = glam::Vec2::new((c.x / c.w + 1.0) * 0.5 * w, (1.0 - c.y / c.w) * 0.5 * h);
        min = min.min(p);
        max = max.max(p);
    }
    pixel_cover(min, max, size)
}

/// The cover of pixel bounds `min`..`max` (y down): offscreen, or the bounds grown by a
/// pixel for the samples at the edges and clamped to the picture.
pub fn pixel_cover(min: glam::Vec2, max: glam::Vec2, size: (u32, u32)) -> Cover {
    let (w, h) = (size.0 as f32, size.1 as f32);
    if max.x <= 0.0 || max.y <= 0.0 || min.x >= w || min.y >= h {
        return Cover::Offscreen;
    }
    let clamp = |v: f32, limit: f32| v.clamp(0.0, limit) as u32;
    Cover::Rect([
        clamp(min.x.floor() - 1.0, w),
        clamp(min.y.floor() - 1.0, h),
        clamp(max.x.ceil() + 1.0, w),
        clamp(max.y.ceil() + 1.0, h),
    ])
}

/// The pixels a sphere (world `centre` and `radius`) can cover. Its projection's extent
/// along each screen axis comes from the two planes through the eye, containing the other
/// screen axis, that touch it: in that axis's plane, the lines from the eye tangent to the
/// circle of the sphere's radius. The built-in sphere's mesh lies inside its sphere.
pub fn sphere_cover(view: Mat4, proj: Mat4, centre: Vec3, radius: f32, size: (u32, u32)) -> Cover {
    let c = view.transform_point3(centre);
    // Distance in front of the eye (view space looks down -z).
    let d = -c.z;
    let mut ndc = [[0.0f32; 2]; 2];
    for (k, (along, scale)) in [(c.x, proj.x_axis.x), (c.y, proj.y_axis.y)].into_iter().enumerate() {
        let l = along.hypot(d);
        // The eye inside the circle, or a tangent at or behind the eye plane.
        if !(l > radius * 1.000_1 && l.is_finite()) {
            return Cover::Unbounded;
        }
        let (mid, half) = (along.atan2(d), (radius / l).asin());
        let (a, b) = (mid - half, mid + half);
        let limit = std::f32::consts::FRAC_PI_2 - 1e-3;
        if a <= -limit || b >= limit {
            return Cover::Unbounded;
        }
        ndc[k] = [scale * a.tan(), scale * b.tan()];
    }
    let (w, h) = (size.0 as f32, size.1 as f32);
    // NDC to pixels, y down.
    let (x0, x1) = ((ndc[0][0] + 1.0) * 0.5 * w, (ndc[0][1] + 1.0) * 0.5 * w);
    let (y0, y1) = ((1.0 - ndc[1][1]) * 0.5 * h, (1.0 - ndc[1][0]) * 0.5 * h);
    pixel_cover(glam::Vec2::new(x0, y0), glam::Vec2::new(x1, y1), size)
}

/// The built-in sphere's silhouette through `clip_from_local`, as triangles over its mesh's
/// `positions` (indices, counter-clockwise), and its corners in NDC in that order; `None`
/// where a vertex is not in front of the eye.
///
/// The mesh is convex, so the front faces it shows from outside cover exactly the convex
/// hull of its projected vertices, whose edges are the mesh's own silhouette edges: drawn
/// from the same vertices through the same vertex shader, the hull's triangles cover the
/// same pixels and samples. Each fragment is shaded where the eye's ray meets the sphere
/// (reflect.wgsl's on_sphere), which needs only a point of that ray inside the sphere, as
/// every point of the hull's triangles is. On lavapipe the mesh's 2 000 small front
/// triangles cost about 3 ms of a 1280x720 frame beyond what a few large ones do (their
/// edges shade 2x2 quads twice). The triangulation splits the polygon in thirds, then
/// each arc in halves, so that its edges stay short.
pub fn sphere_hull(clip_from_local: Mat4, positions: &[Vec3]) -> Option<(Vec<u32>, Vec<glam::Vec2>)> {
    if positions.len() > SPHERE_VERTICES || positions.len() < 3 {
        return None;
    }
    let mut points = Vec::with_capacity(positions.len());
    for (i, p) in positions.iter().enumerate() {
        let c = clip_from_local * p.extend(1.0);
        if !(c.w > 1e-6 && c.is_finite()) {
            return None;
        }
        points.push((glam::Vec2::new(c.x / c.w, c.y / c.w), i as u32));
    }
    drop_interior(&mut points);
    let hull = convex_hull(points);
    let n = hull.len();
    if n < 3 {
        return None;
    }
    let mut out = Vec::with_capacity(3 * (n - 2));
    let mut tri = |a: usize, b: usize, c: usize| out.extend([hull[a].1, hull[b].1, hull[c % n].1]);
    fn halves(i: usize, j: usize, tri: &mut impl FnMut(usize, usize, usize)) {
        if j - i >= 2 {
            let m = (i + j) / 2;
            tri(i, m, j);
            halves(i, m, tri);
            halves(m, j, tri);
        }
    }
    let (b, c) = (n / 3, 2 * n / 3);
    tri(0, b, c);
    halves(0, b, &mut tri);
    halves(b, c, &mut tri);
    halves(c, n, &mut tri);
    Some((out, hull.iter().map(|h| h.0).collect()))
}

/// How far beyond the object's silhouette, in pixels, draw_into lays the layer over the
/// sky: a pixel holds a covered sample only within 0.71 px of the silhouette (0.4 px for
/// the standard 4x positions); past it the layer is empty and the pass discards.
pub const OVER_MARGIN_PX: f32 = 1.5;

/// The convex polygon `corners` (NDC, counter-clockwise) with each side moved outward by
/// `margin` pixels of a picture of `size`, as a fan of triangles in NDC: it holds every
/// point within `margin` of the polygon. Each corner goes where its two moved sides meet.
pub fn grown_hull(corners: &[glam::Vec2], size: (u32, u32), margin: f32) -> Vec<[f32; 2]> {
    let half = 0.5 * glam::Vec2::new(size.0 as f32, size.1 as f32);
    let px: Vec<glam::Vec2> = corners.iter().map(|c| *c * half).collect();
    let n = px.len();
    // Outward normal of the side from corner k to k + 1 (to the right of it, walking
    // counter-clockwise).
    let normal = |k: usize| {
        let d = px[(k + 1) % n] - px[k];
        glam::Vec2::new(d.y, -d.x).normalize_or_zero()
    };
    let grown: Vec<glam::Vec2> = (0..n)
        .map(|k| {
            let (a, b) = (normal((k + n - 1) % n), normal(k));
            // The hull's corners turn by less than a half turn, so 1 + a.b > 0.
            let miter = (a + b) / (1.0 + a.dot(b)).max(1e-3);
            (px[k] + margin * miter) / half
        })
        .collect();
    let mut fan = Vec::with_capacity(3 * n.saturating_sub(2));
    for k in 1..n.saturating_sub(1) {
        fan.extend([grown[0], grown[k], grown[k + 1]].map(|p| p.to_array()));
    }
    fan
}

/// The sky's triangles in NDC: the view, but a polygon inside the silhouette of the sphere
/// of `radius` about `centre` seen from `eye`; `None` where that silhouette is not
/// wholly in front of the eye or lies far off the view.
///
/// The polygon's corners are points of the circle where the tangent rays from the eye
/// touch the sphere: projected, they lie on its silhouette (an ellipse), so the polygon
/// lies inside it. Each corner is joined, along the ray from the projected centre of that
/// circle, to a point far outside the view, and the quadrilaterals between consecutive
/// rays tile the view but the polygon.
pub fn sky_ring(view_proj: Mat4, eye: Vec3, centre: Vec3, radius: f32) -> Option<Vec<[f32; 2]>> {
    let to_eye = eye - centre;
    let d = to_eye.length();
    if !(d > radius * 1.01 && d.is_finite() && radius > 0.0) {
        return None;
    }
    let u = to_eye / d;
    let circle_centre = centre + u * (radius * radius / d);
    let circle_radius = radius * (1.0 - (radius / d).powi(2)).sqrt();
    let (a, b) = u.any_orthonormal_pair();
    let project = |p: Vec3| {
        let c = view_proj * p.extend(1.0);
        // Within wgpu's clip volume in depth (0..w), so neither plane cuts it.
        (c.is_finite() && c.w > 0.0 && c.z >= 0.0 && c.z <= c.w).then(|| glam::Vec2::new(c.x, c.y) / c.w)
    };
    let mid = project(circle_centre)?;
    if mid.abs().max_element() > 4.0 {
        return None;
    }
    let mut corners = Vec::with_capacity(RING_SIDES);
    for k in 0..RING_SIDES {
        let angle = std::f32::consts::TAU * k as f32 / RING_SIDES as f32;
        corners.push(project(circle_centre + circle_radius * (angle.cos() * a + angle.sin() * b))?);
    }
    // Consecutive corners less than a quarter turn apart about `mid`, all turning the same
    // way: then the outer points, 64 from `mid`, make a polygon whose sides pass at least
    // 45 from it, beyond every corner of the view (at most 4 + 1.5 away).
    let turn = (corners[0] - mid).perp_dot(corners[1] - mid).signum();
    const FAR: f32 = 64.0;
    let mut outer = Vec::with_capacity(RING_SIDES);
    for k in 0..RING_SIDES {
        let (p, q) = (corners[k] - mid, corners[(k + 1) % RING_SIDES] - mid);
        if !(p.perp_dot(q) * turn > 0.0 && p.dot(q) > 0.0) {
            return None;
        }
        outer.push(mid + p.normalize() * FAR);
    }
    let mut v = Vec::with_capacity(RING_VERTICES);
    for k in 0..RING_SIDES {
        let n = (k + 1) % RING_SIDES;
        for p in [corners[k], outer[k], outer[n], corners[k], outer[n], corners[n]] {
            v.push(p.to_array());
        }
    }
    Some(v)
}

/// The smaller side, in pixels of a picture of `size`, of the box around the polygon
/// [`sky_ring`]'s triangles leave out (their inner corners: the first vertex of each of
/// its sides' six).
pub fn hole_span_px(ring: &[[f32; 2]], size: (u32, u32)) -> f32 {
    let (mut lo, mut hi) = (glam::Vec2::splat(f32::MAX), glam::Vec2::splat(f32::MIN));
    for p in ring.iter().step_by(6) {
        lo = lo.min(glam::Vec2::from(*p));
        hi = hi.max(glam::Vec2::from(*p));
    }
    let span = (hi - lo) * 0.5 * glam::Vec2::new(size.0 as f32, size.1 as f32);
    span.min_element()
}

/// The layer for pixels `[left, top, right, bottom)`: its size rounded up to
/// [`LAYER_STEP`] (at most the picture's), moved inside the picture, at an even left and
/// top, so that its 2x2 quads are the picture's (they give the derivatives, so the mip
/// levels, of every lookup). Left, top, width, height.
pub fn layer_rect(r: [u32; 4], size: (u32, u32)) -> [u32; 4] {
    let round = |len: u32, limit: u32| len.max(1).div_ceil(LAYER_STEP).saturating_mul(LAYER_STEP).min(limit);
    let fit = |start: u32, end: u32, limit: u32| {
        let start = start & !1;
        let len = round(end - start, limit);
        if start + len <= limit {
            return (start, len);
        }
        // Against the far edge: one pixel longer where the edge would leave an odd start.
        let len = len + (limit - len) % 2;
        (limit - len, len)
    };
    let ((x, w), (y, h)) = (fit(r[0], r[2], size.0), fit(r[1], r[3], size.1));
    [x, y, w, h]
}

/// The clip-space map that takes the picture's pixels `rect` (left, top, width, height)
/// onto a target of the rectangle's size: pixel (left + i, top + j) of the picture is
/// pixel (i, j) of the layer, so the samples fall where they fall in the whole picture.
pub fn onto_rect(rect: [u32; 4], size: (u32, u32)) -> Mat4 {
    let [x0, y0, w, h] = rect.map(|v| v as f32);
    let (fw, fh) = (size.0 as f32, size.1 as f32);
    let (sx, sy) = (fw / w, fh / h);
    // ndc' = s·ndc + t, in clip space x' = s·x + t·w.
    let tx = sx - 1.0 - 2.0 * x0 / w;
    let ty = 1.0 - sy + 2.0 * y0 / h;
    Mat4::from_translation(Vec3::new(tx, ty, 0.0)) * Mat4::from_scale(Vec3::new(sx, sy, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use envmap_core::{Builtin, OrbitCamera, Transform};

    #[test]
    fn the_spheres_silhouette_covers_the_area_its_front_faces_cover() {
        let mesh = Builtin::Sphere.mesh();
        assert_eq!(mesh.positions.len(), SPHERE_VERTICES, "the index buffer's size");
        let positions: Vec<Vec3> = mesh.positions.iter().map(|p| Vec3::from_array(*p)).collect();
        let views = [
            OrbitCamera::default(),
            OrbitCamera { yaw_deg: -70.0, pitch_deg: 40.0, distance: 1.6, ..OrbitCamera::default() },
            OrbitCamera { yaw_deg: 150.0, pitch_deg: -89.0, distance: 30.0, ..OrbitCamera::default() },
        ];
        for cam in views {
            let transform = Transform {
                translation: Vec3::new(0.3, -0.2, 0.1),
                scale: Vec3::new(1.2, 0.8, 1.0),
                ..Default::default()
            };
            let m = cam.view_proj(16.0 / 9.0) * transform.matrix();
            let ndc = |i: u32| {
                let c = m * positions[i as usize].extend(1.0);
                glam::Vec2::new(c.x, c.y) / c.w
            };
            let area = |t: &[u32]| 0.5 * (ndc(t[1]) - ndc(t[0])).perp_dot(ndc(t[2]) - ndc(t[0]));
            let (hull, outline) = sphere_hull(m, &positions).expect("the sphere lies in front of the eye");
            // Counter-clockwise, like the front faces, and n - 2 triangles of n corners.
            assert!(hull.chunks(3).all(|t| area(t) > 0.0), "{:?}", cam);
            let corners: std::collections::BTreeSet<u32> = hull.iter().copied().collect();
            assert_eq!(hull.len() / 3, corners.len() - 2);
            // The mesh is convex: its front faces cover its projection once, as the hull does.
            let front: f32 = mesh.indices.chunks(3).map(area).filter(|a| *a > 0.0).sum();
            let covered: f32 = hull.chunks(3).map(area).sum();
            assert!((covered - front).abs() < 1e-4 * front, "{cam:?}: {covered} against {front}");
            // Grown by the margin, it holds every point that near the silhouette (tried in
            // 16 directions from each corner, and from each side's middle), and little more.
            let size = (1280, 720);
            let fan = grown_hull(&outline, size, OVER_MARGIN_PX);
            let half = 0.5 * glam::Vec2::new(1280.0, 720.0);
            let inside = |p: glam::Vec2| fan.chunks(3).any(|t| inside_triangle(p, t));
            for (k, c) in outline.iter().enumerate() {
                let mid = 0.5 * (*c + outline[(k + 1) % outline.len()]);
                for p in [*c, mid] {
                    for j in 0..16 {
                        let a = std::f32::consts::TAU * j as f32 / 16.0;
                        let near = p + 0.999 * OVER_MARGIN_PX * glam::Vec2::new(a.cos(), a.sin()) / half;
                        assert!(inside(near), "{cam:?}: {near} is within the margin of the silhouette");
                    }
                }
            }
            let px_area = |t: &[[f32; 2]]| {
                let [a, b, c] = [t[0], t[1], t[2]].map(|p| glam::Vec2::from(p) * half);
                0.5 * (b - a).perp_dot(c - a)
            };
            let perimeter: f32 = (0..outline.len())
                .map(|k| ((outline[(k + 1) % outline.len()] - outline[k]) * half).length())
                .sum();
            let (grown, silhouette) = (fan.chunks(3).map(px_area).sum::<f32>(), covered * half.x * half.y);
            let most = silhouette + perimeter * OVER_MARGIN_PX + 4.0 * OVER_MARGIN_PX * OVER_MARGIN_PX;
            assert!(grown > silhouette && grown < most, "{cam:?}: {grown} px², the silhouette {silhouette}");
        }
        // A vertex behind the eye: no silhouette.
        let inside = OrbitCamera { distance: 0.5, ..OrbitCamera::default() };
        assert!(sphere_hull(inside.view_proj(1.0), &positions).is_none());
    }

    fn inside_triangle(p: glam::Vec2, t: &[[f32; 2]]) -> bool {
        let [a, b, c] = [t[0], t[1], t[2]].map(glam::Vec2::from);
        let (d0, d1, d2) = ((b - a).perp_dot(p - a), (c - b).perp_dot(p - b), (a - c).perp_dot(p - c));
        (d0 >= 0.0 && d1 >= 0.0 && d2 >= 0.0) || (d0 <= 0.0 && d1 <= 0.0 && d2 <= 0.0)
    }

    #[test]
    fn the_sky_ring_covers_the_view_but_what_the_sphere_covers() {
        let mut checked = 0;
        for (yaw, pitch, distance, centre, fov) in [
            (0.0, 0.0, 3.0, Vec3::ZERO, 45.0),
            (35.0, 20.0, 2.2, Vec3::ZERO, 45.0),
            (0.0, 0.0, 4.0, Vec3::new(1.4, 0.5, 0.0), 60.0),
            (120.0, -40.0, 1.6, Vec3::ZERO, 90.0),
            (10.0, 5.0, 6.0, Vec3::new(-2.5, 1.0, 0.5), 30.0),
        ] {
            let camera = OrbitCamera {
                yaw_deg: yaw,
                pitch_deg: pitch,
                distance,
                fov_y_deg: fov,
                ..Default::default()
            };
            let aspect = 16.0 / 9.0;
            let view_proj = camera.view_proj(aspect);
            let Some(tris) = sky_ring(view_proj, camera.eye(), centre, 1.0) else { continue };
            checked += 1;
            assert_eq!(tris.len(), RING_VERTICES);
            let eye = camera.eye();
            let unproject = view_proj.inverse();
            for i in 0..=64 {
                for j in 0..=64 {
                    let p = glam::Vec2::new(i as f32 / 32.0 - 1.0, j as f32 / 32.0 - 1.0);
                    let sky = tris.chunks(3).any(|t| inside_triangle(p, t));
                    if sky {
                        continue;
                    }
                    // Left out of the sky: the ray through p must meet the sphere.
                    let far = unproject * p.extend(1.0).extend(1.0);
                    let d = (far.truncate() / far.w - eye).normalize();
                    let q = eye - centre;
                    let (b, c) = (q.dot(d), q.length_squared() - 1.0);
                    assert!(
                        b < 0.0 && b * b - c > 0.0,
                        "camera {yaw} {pitch} {distance}: NDC {p} shows no sky"
                    );
                }
            }
        }
        assert!(checked >= 4, "only {checked} views made a ring");
        // The hole's size on screen: the default view of the unit sphere at 1280x720.
        let camera = OrbitCamera::default();
        let ring = sky_ring(camera.view_proj(16.0 / 9.0), camera.eye(), Vec3::ZERO, 0.99).unwrap();
        let (big, small) = (hole_span_px(&ring, (1280, 720)), hole_span_px(&ring, (128, 72)));
        assert!(big > 300.0 && (small - big / 10.0).abs() < 0.5, "{big} {small} px");
        // The eye inside, or the sphere behind it: no ring.
        let camera = OrbitCamera { distance: 0.5, ..Default::default() };
        assert!(sky_ring(camera.view_proj(1.0), camera.eye(), Vec3::ZERO, 1.0).is_none());
        let camera = OrbitCamera::default();
        let behind = camera.eye() + (camera.eye() - camera.target) * 2.0;
        assert!(sky_ring(camera.view_proj(1.0), camera.eye(), behind, 1.0).is_none());
    }

    #[test]
    fn the_layer_map_puts_each_pixel_centre_on_its_layer_pixel() {
        let size = (1280, 720);
        let rect = [300, 100, 448, 512];
        let m = onto_rect(rect, size);
        for (px, py) in [(300.5f32, 100.5f32), (747.5, 611.5), (512.25, 400.75)] {
            let ndc = glam::Vec4::new(px / 1280.0 * 2.0 - 1.0, 1.0 - py / 720.0 * 2.0, 0.3, 1.0);
            // Any w: the map is applied in clip space.
            let c = m * (ndc * 2.5);
            let (lx, ly) = ((c.x / c.w + 1.0) * 0.5 * 448.0, (1.0 - c.y / c.w) * 0.5 * 512.0);
            assert!(
                (lx - (px - 300.0)).abs() < 1e-3 && (ly - (py - 100.0)).abs() < 1e-3,
                "{px},{py}: {lx},{ly}"
            );
            assert!((c.z / c.w - 0.3).abs() < 1e-6, "depth is kept");
        }
    }

    #[test]
    fn the_sphere_cover_is_tight_holds_every_point_and_knows_when_it_cannot() {
        let size = (640, 480);
        let aspect = 640.0 / 480.0;
        for (yaw, pitch, distance) in [(25.0, 18.0, 3.4), (-70.0, 60.0, 1.6), (140.0, -30.0, 9.0)] {
            let camera = OrbitCamera { yaw_deg: yaw, pitch_deg: pitch, distance, ..Default::default() };
            let (view, proj) = (camera.view(), camera.projection(aspect));
            // A sphere off the target, so that it is seen off the axis.
            let centre = Vec3::new(0.3, -0.2, 0.1);
            let Cover::Rect(r) = sphere_cover(view, proj, centre, 1.0, size) else {
                panic!("the sphere is on screen from {camera:?}")
            };
            let clip = proj * view;
            let (mut lo, mut hi) = (glam::Vec2::splat(f32::INFINITY), glam::Vec2::splat(f32::NEG_INFINITY));
            for i in 0..4000 {
                let (t, p) = (i as f32 * 0.0371, i as f32 * 0.611);
                let v = centre + Vec3::new(t.sin() * p.cos(), t.cos(), t.sin() * p.sin());
                let c = clip * v.extend(1.0);
                let q = glam::Vec2::new((c.x / c.w + 1.0) * 320.0, (1.0 - c.y / c.w) * 240.0);
                // What lies in the picture lies in the rectangle (which the picture clips).
                let q = q.clamp(glam::Vec2::ZERO, glam::Vec2::new(640.0, 480.0));
                assert!(
                    q.x >= r[0] as f32 && q.x <= r[2] as f32 && q.y >= r[1] as f32 && q.y <= r[3] as f32,
                    "{v} at {q} outside {r:?}"
                );
                (lo, hi) = (lo.min(q), hi.max(q));
            }
            // Tight: within 3 pixels of the points' own extent (the rectangle is grown by
            // one, and the points sample the sphere finely but not exactly to its rim).
            for (have, want) in
                [(r[0] as f32, lo.x), (r[1] as f32, lo.y), (r[2] as f32, hi.x), (r[3] as f32, hi.y)]
            {
                assert!((have - want).abs() <= 3.0, "{r:?} against the points' {lo} {hi}");
            }
            // Never looser than the box around it.
            let Cover::Rect(b) =
                screen_cover(clip * Mat4::from_translation(centre), (Vec3::NEG_ONE, Vec3::ONE), size)
            else {
                panic!("the box is on screen")
            };
            assert!((r[2] - r[0]) * (r[3] - r[1]) <= (b[2] - b[0]) * (b[3] - b[1]), "{r:?} against {b:?}");
        }
        let camera = OrbitCamera::default();
        let (view, proj) = (camera.view(), camera.projection(aspect));
        // The eye inside the sphere, the sphere straddling the eye's plane, and behind it.
        assert_eq!(sphere_cover(view, proj, camera.eye(), 0.5, size), Cover::Unbounded);
        let (forward, _) = camera.basis();
        let right = forward.cross(Vec3::Y).normalize();
        assert_eq!(sphere_cover(view, proj, camera.eye() + right * 1.5, 2.0, size), Cover::Unbounded);
        assert_eq!(sphere_cover(view, proj, camera.eye() - forward * 5.0, 1.0, size), Cover::Unbounded);
        // Far to the side, in front of the eye.
        assert_eq!(
            sphere_cover(view, proj, camera.eye() + forward * 5.0 + right * 60.0, 1.0, size),
            Cover::Offscreen
        );
    }

    #[test]
    fn the_cover_holds_the_unit_sphere_and_knows_when_it_cannot() {
        let camera = OrbitCamera::default();
        let size = (640, 480);
        let clip = camera.view_proj(640.0 / 480.0);
        let Cover::Rect(r) = screen_cover(clip, (Vec3::NEG_ONE, Vec3::ONE), size) else {
            panic!("the default sphere is on screen")
        };
        // Every point of the sphere projects inside the rectangle.
        for i in 0..200 {
            let (t, p) = (i as f32 * 0.37, i as f32 * 0.11);
            let v = Vec3::new(t.sin() * p.cos(), t.cos(), t.sin() * p.sin());
            let c = clip * v.extend(1.0);
            let (x, y) = ((c.x / c.w + 1.0) * 320.0, (1.0 - c.y / c.w) * 240.0);
            assert!(
                x > r[0] as f32 && x < r[2] as f32 && y > r[1] as f32 && y < r[3] as f32,
                "{v} at {x},{y}"
            );
        }
        assert!((r[2] - r[0]) < 640 && (r[3] - r[1]) < 480, "the default sphere leaves sky around it: {r:?}");
        // The eye inside the bounds, and an object behind the eye.
        let inside = Mat4::from_translation(camera.eye());
        assert_eq!(screen_cover(clip * inside, (Vec3::NEG_ONE, Vec3::ONE), size), Cover::Unbounded);
        let behind = Mat4::from_translation(camera.eye() * 3.0);
        assert_eq!(screen_cover(clip * behind, (Vec3::NEG_ONE, Vec3::ONE), size), Cover::Unbounded);
        // Far to the right of the view, in front of the eye.
        let yaw = camera.yaw_deg.to_radians();
        let aside = Mat4::from_translation(Vec3::new(yaw.cos(), 0.0, -yaw.sin()) * 50.0);
        assert_eq!(screen_cover(clip * aside, (Vec3::NEG_ONE, Vec3::ONE), size), Cover::Offscreen);
    }

    #[test]
    fn layers_are_rounded_and_kept_inside_the_picture() {
        assert_eq!(layer_rect([10, 20, 110, 90], (1280, 720)), [10, 20, 128, 128]);
        // Odd starts move down to even ones, still holding the rectangle.
        assert_eq!(layer_rect([11, 21, 139, 85], (1280, 720)), [10, 20, 192, 128]);
        assert_eq!(layer_rect([1250, 700, 1280, 720], (1280, 720)), [1216, 656, 64, 64]);
        // Against an odd far edge: one pixel longer, from an even start.
        assert_eq!(layer_rect([1230, 600, 1279, 719], (1279, 719)), [1214, 590, 65, 129]);
        assert_eq!(layer_rect([0, 0, 1280, 720], (1280, 720)), [0, 0, 1280, 720]);
        assert_eq!(layer_rect([5, 5, 6, 6], (40, 30)), [0, 0, 40, 30]);
        // Every rectangle lies in the picture, holds the pixels and starts even.
        for (i, size) in [(1279u32, 719u32), (320, 200), (65, 63)].into_iter().enumerate() {
            for k in 0..500u32 {
                let a = (k * 37 + i as u32 * 11) % size.0;
                let b = (k * 53 + 7) % size.1;
                let r = [a, b, (a + 1 + k * 13 % size.0).min(size.0), (b + 1 + k * 29 % size.1).min(size.1)];
                let [x, y, w, h] = layer_rect(r, size);
                assert!(x % 2 == 0 && y % 2 == 0, "{r:?} -> {x},{y}");
                assert!(x <= r[0] && y <= r[1] && x + w >= r[2] && y + h >= r[3], "{r:?} -> {x},{y},{w},{h}");
                assert!(x + w <= size.0 && y + h <= size.1, "{r:?} -> {x},{y},{w},{h} in {size:?}");
            }
        }
    }
}
