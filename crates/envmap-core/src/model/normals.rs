//! Normals for primitives that have none: area-weighted, and shared between vertices at
//! exactly the same position, so an unindexed mesh is smooth too.

use super::*;

/// Area-weighted vertex normals, shared by vertices at the same position.
pub fn smooth_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let key = |p: &[f32; 3]| p.map(f32::to_bits);
    let mut sums: HashMap<[u32; 3], Vec3> = HashMap::new();
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| Vec3::from_array(positions[i as usize]));
        // The cross product's length is twice the area: larger triangles weigh more.
        let n = (b - a).cross(c - a);
        for &i in t {
            *sums.entry(key(&positions[i as usize])).or_default() += n;
        }
    }
    positions
        .iter()
        .map(|p| sums.get(&key(p)).copied().unwrap_or(Vec3::Y).normalize_or(Vec3::Y).to_array())
        .collect()
}
