//! The mip chain of a cube map, and trilinear lookups in it.
//!
//! A GPU sampler reads a shrunk environment (a curved mirror, a small image) from coarser
//! mip levels; the CPU reference must do the same, or it would alias where the GPU
//! blurs. [`MipChain::build`] makes every level the way the GPU makes its own
//! (`shaders/mipmap.wgsl`, through [`CubeMap::downsample`]), and
//! [`MipChain::sample_lod`] filters trilinearly as a GPU sampler does.
//!
//! The chain owns its level 0 (the cube map itself, moved in, not copied).

use crate::cube::{Face, world_to_cube};
use crate::cubemap::{CubeMap, CubeTexels, mip_size};
use glam::Vec3;

/// Every mip level of a cube map, level 0 first, down to 1 × 1 texel a face.
#[derive(Clone, Debug, PartialEq)]
pub struct MipChain {
    levels: Vec<CubeMap>,
}

impl MipChain {
    /// Build levels 1.. from `cube`, which becomes level 0.
    pub fn build(cube: CubeMap) -> MipChain {
        let count = cube.mip_levels() as usize;
        let mut levels = Vec::with_capacity(count);
        levels.push(cube);
        while levels.len() < count {
            let next = levels.last().map(CubeMap::downsample);
            levels.extend(next);
        }
        MipChain { levels }
    }

    /// Level 0: the cube map itself.
    pub fn base(&self) -> &CubeMap {
        &self.levels[0]
    }

    /// Give level 0 back, dropping the rest.
    pub fn into_base(mut self) -> CubeMap {
        self.levels.swap_remove(0)
    }

    /// Every level, level 0 first.
    pub fn levels(&self) -> &[CubeMap] {
        &self.levels
    }

    /// Number of levels.
    pub fn len(&self) -> u32 {
        self.levels.len() as u32
    }

    /// Always false: a chain has at least level 0.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Mip `level`; levels past the last clamp to it.
    pub fn level(&self, level: u32) -> &CubeMap {
        &self.levels[(level as usize).min(self.levels.len() - 1)]
    }

    /// The texels of mip `level` (levels past the last clamp to it).
    pub fn texels(&self, level: u32) -> &CubeTexels {
        self.level(level).texels()
    }

    /// The linear RGB of texel `(x, y)` on `face` of mip `level`.
    pub fn texel(&self, level: u32, face: Face, x: u32, y: u32) -> Vec3 {
        self.level(level).texel(face, x, y)
    }

    /// Face size of mip `level`.
    pub fn size(&self, level: u32) -> u32 {
        mip_size(self.base().size(), level)
    }

    /// Trilinear lookup along the unit world direction `d` at level of detail `lod` (log2
    /// of texels a pixel): bilinear in the two nearest levels, blended. `lod <= 0` (or NaN)
    /// is exactly [`CubeMap::sample`] of level 0.
    pub fn sample_lod(&self, d: Vec3, lod: f32) -> Vec3 {
        self.sample_cube_lod(world_to_cube(d), lod)
    }

    /// The environment as one pixel sees it along unit world direction `d`, its neighbours
    /// one pixel to the right and one down looking along `d_dx` and `d_dy`: the taps of its
    /// [`footprint`](crate::footprint) (an object's or the sky's), the GPU's
    /// `footprint_lookup`.
    pub fn sample_footprint(
        &self,
        d: Vec3,
        (d_dx, d_dy): (Vec3, Vec3),
        spread: crate::footprint::Spread,
    ) -> Vec3 {
        let c = world_to_cube(d);
        let (dx, dy) = (world_to_cube(d_dx) - c, world_to_cube(d_dy) - c);
        let f = crate::footprint::footprint(self.base().size(), c, dx, dy, spread);
        f.filter(c, |q, lod| self.sample_cube_lod(q, lod))
    }

    /// Trilinear lookup along a cube-space direction at level of detail `lod`.
    pub fn sample_cube_lod(&self, c: Vec3, lod: f32) -> Vec3 {
        let max = (self.len() - 1) as f32;
        let lod = if lod.is_nan() { 0.0 } else { lod.clamp(0.0, max) };
        let l0 = lod.floor();
        let t = lod - l0;
        let a = self.level(l0 as u32).sample_cube(c);
        if t == 0.0 {
            return a;
        }
        a.lerp(self.level(l0 as u32 + 1).sample_cube(c), t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient_cube(size: u32) -> CubeMap {
        CubeMap::from_fn_linear(size, "test", true, |d| (d + Vec3::ONE) * 0.5)
    }

    #[test]
    fn mip_chain_is_the_box_filter() {
        let chain = MipChain::build(crate::builtin::debug(16));
        assert_eq!(chain.len(), 5);
        let cube = chain.base();
        for face in Face::ALL {
            for (x, y) in [(0, 0), (3, 5), (7, 7)] {
                let mut sum = Vec3::ZERO;
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    sum += cube.texel(face, 2 * x + dx, 2 * y + dy);
                }
                let want = crate::color::linear_to_srgb8(sum / 4.0);
                let got = crate::color::linear_to_srgb8(chain.texel(1, face, x, y));
                for k in 0..3 {
                    assert!(got[k].abs_diff(want[k]) <= 1, "{face} ({x},{y}): {got:?} vs {want:?}");
                }
            }
        }
        // The last level is one texel a face; past it, lookups clamp.
        assert!(matches!(chain.texels(4), CubeTexels::Srgb8(d) if d.len() == 24));
        assert_eq!(chain.texels(9), chain.texels(4));
        // A constant environment stays constant at every level.
        let grey = MipChain::build(CubeMap::from_fn_linear(8, "grey", true, |_| Vec3::splat(0.25)));
        for lod in [0.0, 0.5, 1.7, 3.0, 10.0] {
            assert!(
                (grey.sample_lod(Vec3::new(0.3, -0.2, 0.9).normalize(), lod) - Vec3::splat(0.25))
                    .abs()
                    .max_element()
                    < 1e-6
            );
        }
    }

    #[test]
    fn trilinear_lookup_and_level_of_detail() {
        let chain = MipChain::build(gradient_cube(64));
        let cube = chain.base();
        let d = Vec3::new(0.2, 0.5, -0.8).normalize();
        assert_eq!(chain.sample_lod(d, 0.0), cube.sample(d));
        assert_eq!(chain.sample_lod(d, -3.0), cube.sample(d));
        assert_eq!(chain.sample_lod(d, f32::NAN), cube.sample(d));
        // Halfway between levels blends them.
        let mid = chain.sample_lod(d, 1.5);
        let (a, b) = (chain.sample_lod(d, 1.0), chain.sample_lod(d, 2.0));
        assert!((mid - (a + b) * 0.5).abs().max_element() < 1e-6);
        // Level 0 comes back unchanged.
        assert_eq!(chain.clone().into_base(), gradient_cube(64));
    }
}
