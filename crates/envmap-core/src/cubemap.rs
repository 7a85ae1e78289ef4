//! The in-memory cube map and its filtered lookup.
//!
//! Six square faces in GPU layer order (+X, −X, +Y, −Y, +Z, −Z), each stored row by row
//! from the top (`v = 0`), as [`crate::cube`] defines. Two texel formats:
//!
//! - **LDR**: 8-bit sRGB codes, RGBA. They are exactly what an `Rgba8UnormSrgb` texture
//!   holds, so the GPU upload is a copy and both renderers see identical texels. Every
//!   read decodes them to linear; no maths is ever done on sRGB values.
//! - **HDR**: linear `f32` RGBA, from Radiance `.hdr` or OpenEXR files.
//!
//! [`CubeMap::sample`] filters bilinearly *across* face edges, the way a GPU's seamless
//! cube filtering does, so that the CPU reference and the GPU agree along seams.
//!
//! A `CubeMap` is texels and nothing else: it caches no derived data. What is made from
//! it (the mip chain in [`crate::mips`], the GGX-prefiltered chain and the spherical
//! harmonics in [`crate::ibl`]) is built by one explicit call,
//! [`crate::ibl::PreparedEnvironment::prepare`], which both renderers take.

use crate::color::{linear_to_srgb8, srgb8_lut};
use crate::cube::{Face, dir_to_face_uv, face_uv_to_dir, world_to_cube};
use glam::{Vec2, Vec3, Vec4};

/// Texel storage of a [`CubeMap`].
#[derive(Clone, Debug, PartialEq)]
pub enum CubeTexels {
    /// 8-bit sRGB RGBA, all six faces back to back: `6 · size² · 4` bytes.
    Srgb8(Vec<u8>),
    /// Linear RGBA, all six faces back to back: `6 · size² · 4` floats.
    LinearF32(Vec<f32>),
}

/// A cube map: six square faces of `size × size` texels.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeMap {
    size: u32,
    texels: CubeTexels,
    label: String,
}

/// Number of levels in a full mip chain for faces of `size`: `floor(log2(size)) + 1`.
pub fn mip_count(size: u32) -> u32 {
    32 - size.max(1).leading_zeros()
}

/// Face size of mip `level` of a cube with faces of `size`.
pub fn mip_size(size: u32, level: u32) -> u32 {
    (size >> level).max(1)
}

/// One level's texels, read as linear RGB.
#[derive(Clone, Copy)]
struct LevelRef<'a> {
    size: u32,
    texels: &'a CubeTexels,
}

impl LevelRef<'_> {
    #[inline]
    fn texel(&self, face: Face, x: u32, y: u32) -> Vec3 {
        let i = ((face.layer() * self.size as usize + y as usize) * self.size as usize + x as usize) * 4;
        match self.texels {
            CubeTexels::Srgb8(d) => {
                let lut = srgb8_lut();
                Vec3::new(lut[d[i] as usize], lut[d[i + 1] as usize], lut[d[i + 2] as usize])
            }
            CubeTexels::LinearF32(d) => Vec3::new(d[i], d[i + 1], d[i + 2]),
        }
    }

    fn nearest(&self, c: Vec3) -> (Face, u32, u32) {
        let (face, uv) = dir_to_face_uv(c);
        let n = self.size as f32;
        let max = self.size - 1;
        (face, ((uv.x * n) as u32).min(max), ((uv.y * n) as u32).min(max))
    }

    /// Bilinear, seamless lookup along a cube-space direction.
    fn bilinear(&self, c: Vec3) -> Vec3 {
        let (face, uv) = dir_to_face_uv(c);
        let n = self.size as i64;
        let x = uv.x * self.size as f32 - 0.5;
        let y = uv.y * self.size as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let fetch = |i: i64, j: i64| -> Vec3 {
            if (0..n).contains(&i) && (0..n).contains(&j) {
                self.texel(face, i as u32, j as u32)
            } else {
                // Off this face: follow the direction through that texel's centre,
                // extended beyond the face's plane, to the face it really lies on.
                let uv = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let (f2, x2, y2) = self.nearest(face_uv_to_dir(face, uv));
                self.texel(f2, x2, y2)
            }
        };
        let top = fetch(x0, y0).lerp(fetch(x0 + 1, y0), fx);
        let bottom = fetch(x0, y0 + 1).lerp(fetch(x0 + 1, y0 + 1), fx);
        top.lerp(bottom, fy)
    }

    /// The next level down, made as the GPU makes it.
    fn downsample(&self) -> CubeTexels {
        use rayon::prelude::*;
        let size = mip_size(self.size, 1);
        let n = size as usize;
        let texel = |i: usize| {
            let face = Face::ALL[i / (n * n)];
            let (y, x) = ((i / n) % n, i % n);
            let uv = Vec2::new((x as f32 + 0.5) / size as f32, (y as f32 + 0.5) / size as f32);
            self.bilinear(face_uv_to_dir(face, uv))
        };
        match self.texels {
            CubeTexels::Srgb8(_) => {
                let mut data = vec![0u8; 6 * n * n * 4];
                data.par_chunks_mut(4).enumerate().for_each(|(i, px)| {
                    let [r, g, b] = linear_to_srgb8(texel(i));
                    px.copy_from_slice(&[r, g, b, 255]);
                });
                CubeTexels::Srgb8(data)
            }
            CubeTexels::LinearF32(_) => {
                let mut data = vec![0.0f32; 6 * n * n * 4];
                data.par_chunks_mut(4).enumerate().for_each(|(i, px)| {
                    let c = texel(i);
                    px.copy_from_slice(&[c.x, c.y, c.z, 1.0]);
                });
                CubeTexels::LinearF32(data)
            }
        }
    }
}

/// An invariant of [`CubeMap`] was broken by the caller.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cube map data has {got} values, but six faces of {size}x{size} RGBA need {want}")]
pub struct CubeSizeError {
    size: u32,
    got: usize,
    want: usize,
}

impl crate::cube::Convention {
    /// `cube`, with its texels moved so that a renderer of this convention shows what
    /// envmap shows of `cube` (three.js: a half turn about +Y; envmap: unchanged).
    pub fn reorient(self, cube: CubeMap) -> CubeMap {
        match self {
            crate::cube::Convention::Envmap => cube,
            crate::cube::Convention::ThreeJs => cube.turned_half_about_y(),
        }
    }
}

impl CubeMap {
    /// Wrap six faces of 8-bit sRGB RGBA data.
    pub fn from_srgb8(size: u32, data: Vec<u8>, label: impl Into<String>) -> Result<Self, CubeSizeError> {
        Self::new(size, CubeTexels::Srgb8(data), label.into())
    }

    /// Wrap six faces of linear `f32` RGBA data.
    pub fn from_linear_f32(
        size: u32,
        data: Vec<f32>,
        label: impl Into<String>,
    ) -> Result<Self, CubeSizeError> {
        Self::new(size, CubeTexels::LinearF32(data), label.into())
    }

    fn new(size: u32, texels: CubeTexels, label: String) -> Result<Self, CubeSizeError> {
        let got = match &texels {
            CubeTexels::Srgb8(d) => d.len(),
            CubeTexels::LinearF32(d) => d.len(),
        };
        let want = 6 * size as usize * size as usize * 4;
        if size == 0 || got != want {
            return Err(CubeSizeError { size, got, want });
        }
        Ok(CubeMap { size, texels, label })
    }

    /// Build a cube map by evaluating `f` at the centre of every texel, given the texel's
    /// unit **world** direction. Runs on all cores.
    pub fn from_fn_linear(
        size: u32,
        label: impl Into<String>,
        hdr: bool,
        f: impl Fn(Vec3) -> Vec3 + Sync,
    ) -> Self {
        Self::from_fn_linear_supersampled(size, 1, label, hdr, f)
    }

    /// As [`CubeMap::from_fn_linear`], but `f` gets the texel's unit **cube-space**
    /// direction.
    pub fn from_cube_fn(
        size: u32,
        label: impl Into<String>,
        hdr: bool,
        f: impl Fn(Vec3) -> Vec3 + Sync,
    ) -> Self {
        Self::from_fn_linear(size, label, hdr, |d| f(world_to_cube(d)))
    }

    /// As [`CubeMap::from_fn_linear`], averaging `k × k` evenly spread evaluations a
    /// texel (a box filter over the texel's area).
    pub fn from_fn_linear_supersampled(
        size: u32,
        k: u32,
        label: impl Into<String>,
        hdr: bool,
        f: impl Fn(Vec3) -> Vec3 + Sync,
    ) -> Self {
        let label = label.into();
        if hdr {
            return Self::from_fn_rgba_supersampled(size, k, label, |d| f(d).extend(1.0));
        }
        use rayon::prelude::*;
        let n = size as usize;
        let mut data = vec![0u8; 6 * n * n * 4];
        data.par_chunks_mut(4).enumerate().for_each(|(i, px)| {
            let [r, g, b] = linear_to_srgb8(supersampled_texel(size, k, i, &f));
            px.copy_from_slice(&[r, g, b, 255]);
        });
        CubeMap { size, texels: CubeTexels::Srgb8(data), label }
    }

    /// A linear HDR cube map whose texels, alpha too, each average `k × k` evaluations
    /// of `f` over the texel's area (`f` gets the unit world direction): a probe's bake
    /// keeps one over the distance in alpha.
    pub fn from_fn_rgba_supersampled(
        size: u32,
        k: u32,
        label: impl Into<String>,
        f: impl Fn(Vec3) -> Vec4 + Sync,
    ) -> Self {
        use rayon::prelude::*;
        let n = size as usize;
        let mut data = vec![0.0f32; 6 * n * n * 4];
        data.par_chunks_mut(4).enumerate().for_each(|(i, px)| {
            px.copy_from_slice(&supersampled_texel(size, k, i, &f).to_array());
        });
        CubeMap { size, texels: CubeTexels::LinearF32(data), label: label.into() }
    }

    /// The alpha of texel `(x, y)` on `face` (1 for most cube maps; a probe's bake keeps
    /// one over the distance there).
    pub fn texel_alpha(&self, face: Face, x: u32, y: u32) -> f32 {
        let i = face.layer() * self.face_len() + ((y * self.size + x) * 4 + 3) as usize;
        match &self.texels {
            CubeTexels::LinearF32(d) => d[i],
            CubeTexels::Srgb8(d) => d[i] as f32 / 255.0,
        }
    }

    /// Whether any texel's alpha is other than 1 (a probe's bake with its distances).
    pub fn has_alpha(&self) -> bool {
        match &self.texels {
            CubeTexels::LinearF32(d) => d.chunks_exact(4).any(|p| p[3] != 1.0),
            CubeTexels::Srgb8(d) => d.chunks_exact(4).any(|p| p[3] != 255),
        }
    }

    /// Take `src`'s alpha, texel for texel, where both are HDR and of one size (a probe's
    /// distances, onto the prefiltered level that stands for its mirror cube); false,
    /// and nothing changed, otherwise.
    pub fn take_alpha_of(&mut self, src: &CubeMap) -> bool {
        let (CubeTexels::LinearF32(to), CubeTexels::LinearF32(from)) = (&mut self.texels, &src.texels) else {
            return false;
        };
        if self.size != src.size {
            return false;
        }
        for (t, f) in to.chunks_exact_mut(4).zip(from.chunks_exact(4)) {
            t[3] = f[3];
        }
        true
    }

    /// The alpha channel as a cube map of its own (in red, green and blue; alpha 1): what
    /// the CPU reference filters a probe's distances through, as the GPU filters the alpha.
    pub fn alpha_cube(&self) -> CubeMap {
        let n = self.size;
        let mut data = Vec::with_capacity(self.face_len() * 6);
        for face in Face::ALL {
            for y in 0..n {
                for x in 0..n {
                    let a = self.texel_alpha(face, x, y);
                    data.extend_from_slice(&[a, a, a, 1.0]);
                }
            }
        }
        CubeMap { size: n, texels: CubeTexels::LinearF32(data), label: format!("{} (alpha)", self.label) }
    }

    /// The same texels as linear floats (a copy; an HDR map is cloned as it is).
    pub fn to_linear_f32(&self) -> CubeMap {
        match &self.texels {
            CubeTexels::LinearF32(_) => self.clone(),
            CubeTexels::Srgb8(data) => {
                let lut = srgb8_lut();
                let floats = data
                    .chunks_exact(4)
                    .flat_map(|p| {
                        [lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize], p[3] as f32 / 255.0]
                    })
                    .collect();
                CubeMap { size: self.size, texels: CubeTexels::LinearF32(floats), label: self.label.clone() }
            }
        }
    }

    /// The same texels turned by a half turn about +Y in cube space: the texel along
    /// `(x, y, z)` is the one this map has along `(−x, y, −z)`. Texel centres land on texel
    /// centres, so this moves texels and changes none. It takes a face set from envmap's
    /// convention to three.js's ([`crate::cube::Convention`]).
    pub fn turned_half_about_y(&self) -> CubeMap {
        let n = self.size as usize;
        let source = |i: usize| {
            let face = Face::ALL[i / (n * n)];
            let (y, x) = ((i / n) % n, i % n);
            let uv = Vec2::new((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
            let c = face_uv_to_dir(face, uv);
            let (f, sx, sy) = self.nearest_texel(Vec3::new(-c.x, c.y, -c.z));
            (f.layer() * n + sy as usize) * n + sx as usize
        };
        let texels = match &self.texels {
            CubeTexels::Srgb8(d) => {
                CubeTexels::Srgb8((0..6 * n * n).flat_map(|i| d[source(i) * 4..][..4].to_vec()).collect())
            }
            CubeTexels::LinearF32(d) => {
                CubeTexels::LinearF32((0..6 * n * n).flat_map(|i| d[source(i) * 4..][..4].to_vec()).collect())
            }
        };
        CubeMap { size: self.size, texels, label: self.label.clone() }
    }

    /// Rename the cube map (its label names it in messages and the viewer).
    pub fn set_label(&mut self, label: impl Into<String>) {
        self.label = label.into();
    }

    /// Face edge length in texels.
    pub fn size(&self) -> u32 {
        self.size
    }

    /// Whether texels are linear floats (HDR) rather than 8-bit sRGB.
    pub fn is_hdr(&self) -> bool {
        matches!(self.texels, CubeTexels::LinearF32(_))
    }

    /// Where the cube map came from (a path or a built-in name).
    pub fn label(&self) -> &str {
        &self.label
    }

    /// The raw texels.
    pub fn texels(&self) -> &CubeTexels {
        &self.texels
    }

    /// Bytes of texel data held.
    pub fn byte_len(&self) -> usize {
        match &self.texels {
            CubeTexels::Srgb8(d) => d.len(),
            CubeTexels::LinearF32(d) => d.len() * 4,
        }
    }

    /// The 8-bit sRGB RGBA data of one face, if this is an LDR cube map.
    pub fn face_srgb8(&self, face: Face) -> Option<&[u8]> {
        let n = self.face_len();
        match &self.texels {
            CubeTexels::Srgb8(d) => Some(&d[face.layer() * n..][..n]),
            CubeTexels::LinearF32(_) => None,
        }
    }

    /// The linear RGBA data of one face, if this is an HDR cube map.
    pub fn face_linear_f32(&self, face: Face) -> Option<&[f32]> {
        let n = self.face_len();
        match &self.texels {
            CubeTexels::LinearF32(d) => Some(&d[face.layer() * n..][..n]),
            CubeTexels::Srgb8(_) => None,
        }
    }

    /// Values (not texels) per face.
    fn face_len(&self) -> usize {
        self.size as usize * self.size as usize * 4
    }

    fn level0(&self) -> LevelRef<'_> {
        LevelRef { size: self.size, texels: &self.texels }
    }

    /// Number of mip levels a full chain of this cube has, down to 1 × 1.
    pub fn mip_levels(&self) -> u32 {
        mip_count(self.size)
    }

    /// The linear RGB of texel `(x, y)` on `face`; `x` and `y` must be `< size`.
    #[inline]
    pub fn texel(&self, face: Face, x: u32, y: u32) -> Vec3 {
        self.level0().texel(face, x, y)
    }

    /// The next mip level, made as the GPU makes it (`shaders/mipmap.wgsl`): each texel is
    /// one seamless bilinear tap of this level at the texel's centre, which for even sizes
    /// is the 2 × 2 box average.
    pub fn downsample(&self) -> CubeMap {
        CubeMap {
            size: mip_size(self.size, 1),
            texels: self.level0().downsample(),
            label: self.label.clone(),
        }
    }

    /// The nearest texel to a cube-space direction.
    pub fn nearest_texel(&self, c: Vec3) -> (Face, u32, u32) {
        self.level0().nearest(c)
    }

    /// The environment's radiance along the unit **world** direction `d`, filtered
    /// bilinearly and seamlessly across face edges, from level 0.
    #[inline]
    pub fn sample(&self, d: Vec3) -> Vec3 {
        self.sample_cube(world_to_cube(d))
    }

    /// Bilinear, seamless lookup along a cube-space direction, from level 0.
    pub fn sample_cube(&self, c: Vec3) -> Vec3 {
        self.level0().bilinear(c)
    }

    /// The mean linear colour of all texels, weighted by the solid angle each covers.
    pub fn mean_radiance(&self) -> Vec3 {
        let n = self.size;
        let mut sum = Vec4::ZERO;
        for face in Face::ALL {
            for y in 0..n {
                for x in 0..n {
                    let u = 2.0 * (x as f32 + 0.5) / n as f32 - 1.0;
                    let v = 2.0 * (y as f32 + 0.5) / n as f32 - 1.0;
                    // Solid angle of a texel ∝ (1 + u² + v²)^(-3/2).
                    let w = (1.0 + u * u + v * v).powf(-1.5);
                    sum += self.texel(face, x, y).extend(1.0) * w;
                }
            }
        }
        sum.truncate() / sum.w
    }
}

/// Texel `i` (faces in layer order, rows from the top) of a cube of `size²` faces: the
/// mean of `f` at `k × k` evenly spread directions over its area.
fn supersampled_texel<T>(size: u32, k: u32, i: usize, f: &impl Fn(Vec3) -> T) -> T
where
    T: std::ops::Add<Output = T> + std::ops::Div<f32, Output = T> + Default,
{
    let n = size as usize;
    let k = k.max(1);
    let face = Face::ALL[i / (n * n)];
    let (y, x) = ((i / n) % n, i % n);
    let mut sum = T::default();
    for sy in 0..k {
        for sx in 0..k {
            let uv = Vec2::new(
                (x as f32 + (sx as f32 + 0.5) / k as f32) / size as f32,
                (y as f32 + (sy as f32 + 0.5) / k as f32) / size as f32,
            );
            sum = sum + f(crate::cube::cube_to_world(face_uv_to_dir(face, uv).normalize()));
        }
    }
    sum / (k * k) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_half_turn_moves_texels_and_twice_is_none() {
        let cube = crate::builtin::debug(8);
        let turned = cube.turned_half_about_y();
        assert_ne!(turned, cube);
        assert_eq!(turned.turned_half_about_y(), cube);
        // What +Z showed now faces −Z, +X's faces −X; up stays up.
        for d in [Vec3::NEG_Z, Vec3::X, Vec3::Y, Vec3::new(0.3, -0.8, 0.4)] {
            let d = (d + Vec3::new(0.1, 0.2, 0.05)).normalize();
            let from = Vec3::new(-d.x, d.y, -d.z);
            assert!((turned.sample_cube(d) - cube.sample_cube(from)).length() < 1e-5, "{d}");
        }
    }
    use crate::cube::cube_to_world;

    fn gradient_cube(size: u32) -> CubeMap {
        // A smooth function of direction: seamless filtering must reproduce it closely
        // everywhere, across edges and corners included.
        CubeMap::from_fn_linear(size, "test", true, |d| (d + Vec3::ONE) * 0.5)
    }

    #[test]
    fn size_is_checked() {
        assert!(CubeMap::from_srgb8(2, vec![0; 6 * 2 * 2 * 4], "x").is_ok());
        let e = CubeMap::from_srgb8(2, vec![0; 10], "x").unwrap_err();
        assert!(e.to_string().contains("need 96"));
        assert!(CubeMap::from_linear_f32(0, vec![], "x").is_err());
    }

    #[test]
    fn texel_centres_sample_exactly() {
        let cube = gradient_cube(8);
        for face in Face::ALL {
            for (x, y) in [(0, 0), (3, 5), (7, 7)] {
                let uv = Vec2::new((x as f32 + 0.5) / 8.0, (y as f32 + 0.5) / 8.0);
                let d = cube_to_world(face_uv_to_dir(face, uv).normalize());
                let s = cube.sample(d);
                assert!((s - cube.texel(face, x, y)).abs().max_element() < 1e-5);
            }
        }
    }

    #[test]
    fn filtering_is_seamless_across_edges_and_corners() {
        let cube = gradient_cube(16);
        // Walk great circles that cross every face edge; the filtered value must stay
        // close to the smooth function, which it would not if edges clamped.
        let mut worst = 0.0f32;
        for k in 0..2000 {
            let t = k as f32 / 2000.0 * std::f32::consts::TAU;
            for d in [
                Vec3::new(t.cos(), t.sin(), 0.0),
                Vec3::new(0.0, t.cos(), t.sin()),
                Vec3::new(t.sin(), 0.0, t.cos()),
                Vec3::new(t.cos(), t.sin(), t.cos()).normalize(),
                Vec3::new(1.0, 1.0, 1.0).normalize() * t.cos()
                    + Vec3::new(1.0, -1.0, 0.0).normalize() * t.sin(),
            ] {
                let want = (d + Vec3::ONE) * 0.5;
                worst = worst.max((cube.sample(d) - want).abs().max_element());
            }
        }
        // The function changes by ~1/16 across a texel; bilinear error is far below that.
        assert!(worst < 0.03, "worst {worst}");
    }

    #[test]
    fn ldr_round_trip_and_mean() {
        let cube = CubeMap::from_fn_linear(4, "grey", false, |_| Vec3::splat(0.5));
        assert!(!cube.is_hdr());
        assert_eq!(cube.face_srgb8(Face::NegZ).unwrap().len(), 64);
        let m = cube.mean_radiance();
        assert!((m - Vec3::splat(0.5)).abs().max_element() < 0.003, "{m}");
    }
}
