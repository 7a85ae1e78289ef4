//! The convex hull of a mesh's projected vertices (Andrew's monotone chain), with a filter
//! that drops the vertices well inside it first: [`super::screen::sphere_hull`] draws the
//! built-in sphere's silhouette from it every frame.

/// The corners of the convex hull of `points` (NDC, with their vertex indices),
/// counter-clockwise: Andrew's monotone chain, the lower hull left to right, then the
/// upper right to left, each dropping points that do not turn left (duplicates and
/// collinear ones).
pub(super) fn convex_hull(mut points: Vec<(glam::Vec2, u32)>) -> Vec<(glam::Vec2, u32)> {
    points.sort_by(|a, b| a.0.x.total_cmp(&b.0.x).then(a.0.y.total_cmp(&b.0.y)));
    let turn = |o: glam::Vec2, a: glam::Vec2, b: glam::Vec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<(glam::Vec2, u32)> = Vec::with_capacity(2 * 64 + 2);
    let mut chain = |ordered: &mut dyn Iterator<Item = &(glam::Vec2, u32)>| {
        let start = hull.len();
        for &p in ordered {
            while hull.len() >= start + 2 && turn(hull[hull.len() - 2].0, hull[hull.len() - 1].0, p.0) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        // The last point starts the other chain.
        hull.pop();
    };
    chain(&mut points.iter());
    chain(&mut points.iter().rev());
    hull
}

/// Directions [`drop_interior`] finds the points furthest along.
const FILTER_DIRECTIONS: usize = 32;

/// Drop the points that lie well inside the polygon of the furthest ones along
/// [`FILTER_DIRECTIONS`] directions (Akl and Toussaint's filter, with more directions: a
/// projected sphere's vertices crowd towards its rim), which cannot be corners of the
/// hull, so that the sort that follows has about the rim's points only: the sort was most
/// of the frame plan's time on the browser's main thread. A point within a small
/// tolerance of that polygon's sides is kept, so the hull is exactly that of all points.
pub(super) fn drop_interior(points: &mut Vec<(glam::Vec2, u32)>) {
    let Some(first) = points.first() else { return };
    let directions: [glam::Vec2; FILTER_DIRECTIONS] = std::array::from_fn(|k| {
        glam::Vec2::from_angle(std::f32::consts::TAU * k as f32 / FILTER_DIRECTIONS as f32)
    });
    let mut ring = [first.0; FILTER_DIRECTIONS];
    let mut best = directions.map(|d| d.dot(first.0));
    for &(p, _) in points.iter() {
        for k in 0..FILTER_DIRECTIONS {
            let along = directions[k].dot(p);
            if along > best[k] {
                (best[k], ring[k]) = (along, p);
            }
        }
    }
    // Furthest points in the order of their directions go round counter-clockwise (y up).
    let extent = (best[0] + best[FILTER_DIRECTIONS / 2])
        .max(best[FILTER_DIRECTIONS / 4] + best[3 * FILTER_DIRECTIONS / 4]);
    if !(extent > 0.0 && extent.is_finite()) {
        return;
    }
    // A side's cross product with a point is the side's length times the point's distance
    // from it; the margin is far above that product's rounding.
    let sides: Vec<(glam::Vec2, glam::Vec2, f32)> = (0..FILTER_DIRECTIONS)
        .map(|k| (ring[k], ring[(k + 1) % FILTER_DIRECTIONS]))
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (a, b - a, 1e-5 * extent * (b - a).length()))
        .collect();
    if sides.len() < 3 {
        return;
    }
    points.retain(|&(p, _)| !sides.iter().all(|&(a, side, margin)| side.perp_dot(p - a) > margin));
}

#[cfg(test)]
mod tests {
    use super::*;
    use envmap_core::{Builtin, OrbitCamera, Transform};
    use glam::Vec3;

    #[test]
    fn the_interior_filter_leaves_the_hull_as_it_was_and_drops_most_points() {
        let mesh = Builtin::Sphere.mesh();
        let positions: Vec<Vec3> = mesh.positions.iter().map(|p| Vec3::from_array(*p)).collect();
        let mut rng = 0x2545_f491_u32;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 17;
            rng ^= rng << 5;
            rng as f32 / u32::MAX as f32
        };
        let mut most = 0.0f32;
        for k in 0..200 {
            let cam = OrbitCamera {
                yaw_deg: 360.0 * next(),
                pitch_deg: 178.0 * next() - 89.0,
                distance: 1.5 + 30.0 * next() * next(),
                ..OrbitCamera::default()
            };
            let transform = Transform {
                translation: Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5),
                scale: Vec3::new(0.3 + next(), 0.3 + next(), 0.3 + next()),
                ..Default::default()
            };
            let m = cam.view_proj(0.5 + 2.0 * next()) * transform.matrix();
            let clip: Vec<glam::Vec4> = positions.iter().map(|p| m * p.extend(1.0)).collect();
            if clip.iter().any(|c| c.w < 1e-3) {
                continue;
            }
            let all: Vec<(glam::Vec2, u32)> =
                clip.iter().enumerate().map(|(i, c)| (glam::Vec2::new(c.x, c.y) / c.w, i as u32)).collect();
            let mut kept = all.clone();
            drop_interior(&mut kept);
            most = most.max(kept.len() as f32 / all.len() as f32);
            assert_eq!(convex_hull(kept), convex_hull(all), "{k}: {cam:?}");
        }
        assert!(most < 0.3, "kept at most {:.0} % of the points", 100.0 * most);
    }
}
