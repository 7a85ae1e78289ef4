//! The environment as both renderers take it: a cube map and what is derived from it,
//! built by one explicit call, off the UI thread, and only as far as the scene needs.
//!
//! A mirror scene on the GPU needs nothing but the texels (the GPU makes its own mips);
//! a rough one needs the GGX-prefiltered chain, which the GPU also makes where it can
//! render to the texture's format; diffuse light needs the spherical harmonics, which
//! only the CPU computes; and the CPU reference needs the mip chain for every lookup.
//! [`Needs`] says which parts a scene and a renderer call for, and
//! [`PreparedEnvironment::prepare`] builds the missing ones. Nothing is computed lazily
//! behind the caller's back, so no lookup can stall, and no parallel loop can re-enter
//! itself through a cache.
//!
//! Cloning is cheap: the parts are shared, so a loader thread can take a clone, add a
//! part, and send it back while the renderer keeps drawing with the one it has.

use super::prefilter::prefilter;
use super::sh::{irradiance_coefficients, project_sh9};
use crate::cubemap::{CubeMap, CubeTexels};
use crate::mips::MipChain;
use crate::scene::Scene;
use glam::Vec3;
use std::sync::Arc;

/// Which derived parts of an environment are wanted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Needs {
    /// The CPU mip chain ([`MipChain`]).
    pub mips: bool,
    /// The GGX-prefiltered chain, made on the CPU ([`super::prefilter()`]).
    pub prefiltered: bool,
    /// The nine spherical-harmonic coefficients ([`super::project_sh9`]).
    pub sh9: bool,
}

impl Needs {
    /// No derived part at all: what a mirror scene on the GPU needs.
    pub const NOTHING: Needs = Needs { mips: false, prefiltered: false, sh9: false };

    /// What the CPU reference renderer needs to draw `scene`: the mip chain always (every
    /// lookup is trilinear), the prefiltered chain for a rough object, the harmonics for
    /// diffuse light. (The CPU reads the chain for a rough object even with environment
    /// mapping off, so this is wider than [`Scene::glossy`].)
    pub fn cpu_render(scene: &Scene) -> Needs {
        Needs {
            mips: true,
            prefiltered: (scene.object.is_some() && scene.material.roughness > 0.0 && !scene.dynamic_on())
                || scene.props.iter().any(|p| p.material.roughness > 0.0),
            sh9: scene.diffuse_from_sh(),
        }
    }

    /// Both sets of parts.
    pub fn union(self, other: Needs) -> Needs {
        Needs {
            mips: self.mips || other.mips,
            prefiltered: self.prefiltered || other.prefiltered,
            sh9: self.sh9 || other.sh9,
        }
    }

    /// Whether nothing is wanted.
    pub fn is_nothing(self) -> bool {
        self == Needs::NOTHING
    }
}

/// Level 0 alone, or the whole mip chain (which owns level 0).
#[derive(Clone, Debug)]
enum Base {
    Cube(CubeMap),
    Chain(MipChain),
}

/// The GGX-prefiltered chain and how long it took.
#[derive(Debug)]
struct Prefiltered {
    levels: Vec<CubeMap>,
    ms: f64,
}

/// A cube map with the parts derived from it that have been prepared so far, and a key
/// that identifies its texels.
#[derive(Clone, Debug)]
pub struct PreparedEnvironment {
    base: Arc<Base>,
    prefiltered: Option<Arc<Prefiltered>>,
    sh9: Option<[Vec3; 9]>,
    key: u64,
}

impl PreparedEnvironment {
    /// Take `cube`, hash its texels (so call this off the UI thread) and prepare nothing
    /// else yet.
    pub fn new(cube: CubeMap) -> Self {
        let key = content_key(&cube);
        PreparedEnvironment { base: Arc::new(Base::Cube(cube)), prefiltered: None, sh9: None, key }
    }

    /// [`PreparedEnvironment::new`] followed by [`PreparedEnvironment::prepare`].
    pub fn with(cube: CubeMap, needs: Needs) -> Self {
        let mut env = Self::new(cube);
        env.prepare(needs);
        env
    }

    /// Build the parts in `needs` that are not there yet. The prefiltered chain and the
    /// harmonics are made from the mip chain, so either builds it too.
    pub fn prepare(&mut self, needs: Needs) {
        let needs_chain = needs.mips
            || (needs.prefiltered && self.prefiltered.is_none())
            || (needs.sh9 && self.sh9.is_none());
        if needs_chain && let Base::Cube(_) = *self.base {
            let base = std::mem::replace(&mut self.base, Arc::new(Base::Cube(empty())));
            let cube = match Arc::unwrap_or_clone(base) {
                Base::Cube(c) => c,
                Base::Chain(m) => m.into_base(),
            };
            self.base = Arc::new(Base::Chain(MipChain::build(cube)));
        }
        let Base::Chain(chain) = &*self.base else { return };
        if needs.prefiltered && self.prefiltered.is_none() {
            let start = web_time::Instant::now();
            let levels = prefilter(chain);
            let ms = start.elapsed().as_secs_f64() * 1e3;
            self.prefiltered = Some(Arc::new(Prefiltered { levels, ms }));
        }
        if needs.sh9 && self.sh9.is_none() {
            self.sh9 = Some(project_sh9(chain));
        }
    }

    /// The parts of `needs` that are still missing.
    pub fn missing(&self, needs: Needs) -> Needs {
        Needs {
            mips: needs.mips && self.mips().is_none(),
            prefiltered: needs.prefiltered && self.prefiltered.is_none(),
            sh9: needs.sh9 && self.sh9.is_none(),
        }
    }

    /// Whether every part of `needs` is there.
    pub fn has(&self, needs: Needs) -> bool {
        self.missing(needs).is_nothing()
    }

    /// The cube map itself.
    pub fn cube(&self) -> &CubeMap {
        match &*self.base {
            Base::Cube(c) => c,
            Base::Chain(m) => m.base(),
        }
    }

    /// The mip chain, if prepared.
    pub fn mips(&self) -> Option<&MipChain> {
        match &*self.base {
            Base::Cube(_) => None,
            Base::Chain(m) => Some(m),
        }
    }

    /// The GGX-prefiltered chain made on the CPU, if prepared.
    pub fn prefiltered(&self) -> Option<&[CubeMap]> {
        self.prefiltered.as_deref().map(|p| p.levels.as_slice())
    }

    /// How long the CPU prefilter took, in milliseconds, if it ran.
    pub fn prefilter_ms(&self) -> Option<f64> {
        self.prefiltered.as_deref().map(|p| p.ms)
    }

    /// The radiance's nine spherical-harmonic coefficients, if prepared.
    pub fn sh9(&self) -> Option<&[Vec3; 9]> {
        self.sh9.as_ref()
    }

    /// The coefficients the shaders use for diffuse light
    /// ([`super::irradiance_coefficients`]), if the harmonics are prepared.
    pub fn irradiance(&self) -> Option<[Vec3; 9]> {
        self.sh9.as_ref().map(irradiance_coefficients)
    }

    /// A hash of the texels and the size: the same environment loaded again has the
    /// same key, so a renderer can reuse what it made from it.
    pub fn key(&self) -> u64 {
        self.key
    }

    /// Where the cube map came from.
    pub fn label(&self) -> &str {
        self.cube().label()
    }
}

/// A placeholder for the moment a cube is moved out of its `Arc`.
fn empty() -> CubeMap {
    CubeMap::from_srgb8(1, vec![0; 24], "").unwrap_or_else(|_| unreachable!("1x1 faces are valid"))
}

/// FNV-1a over the texels' 64-bit words (and the size and format), a pass over memory
/// at a few GB/s: cheap next to decoding, which is why it runs on the loader's thread.
pub fn content_key(cube: &CubeMap) -> u64 {
    let (bytes, hdr): (&[u8], u64) = match cube.texels() {
        CubeTexels::Srgb8(d) => (d, 0),
        CubeTexels::LinearF32(d) => (bytemuck::cast_slice(d), 1),
    };
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ (cube.size() as u64) ^ (hdr << 40);
    let mut words = bytes.chunks_exact(8);
    for w in &mut words {
        let v = u64::from_le_bytes([w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7]]);
        h = (h ^ v).wrapping_mul(0x0000_0100_0000_01b3);
    }
    for &b in words.remainder() {
        h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prepares_only_what_is_asked_and_keeps_the_key() {
        let cube = crate::builtin::debug(16);
        let mut env = PreparedEnvironment::new(cube.clone());
        let key = env.key();
        assert!(env.mips().is_none() && env.prefiltered().is_none() && env.sh9().is_none());
        assert!(env.has(Needs::NOTHING));
        env.prepare(Needs { sh9: true, ..Needs::NOTHING });
        // The harmonics come from the chain, so it is there too; the prefilter is not.
        assert!(env.sh9().is_some() && env.mips().is_some() && env.prefiltered().is_none());
        let shared = env.clone();
        env.prepare(Needs { prefiltered: true, ..Needs::NOTHING });
        assert_eq!(env.prefiltered().map(<[CubeMap]>::len), Some(5));
        assert!(shared.prefiltered().is_none(), "a clone keeps what it had");
        assert_eq!(env.key(), key);
        assert_eq!(env.cube(), &cube);
        // The same texels give the same key; one texel changed, another.
        assert_eq!(PreparedEnvironment::new(cube.clone()).key(), key);
        let crate::cubemap::CubeTexels::Srgb8(mut d) = cube.texels().clone() else { unreachable!() };
        d[77] ^= 1;
        let other = CubeMap::from_srgb8(16, d, "changed").expect("same size");
        assert_ne!(PreparedEnvironment::new(other).key(), key);
    }

    #[test]
    fn the_cpu_needs_follow_the_scene() {
        let mut scene = Scene::default();
        assert_eq!(Needs::cpu_render(&scene), Needs { mips: true, ..Needs::NOTHING });
        scene.material.roughness = 0.5;
        scene.diffuse_ibl = true;
        assert_eq!(Needs::cpu_render(&scene), Needs { mips: true, prefiltered: true, sh9: true });
        scene.object = None;
        assert_eq!(Needs::cpu_render(&scene), Needs { mips: true, ..Needs::NOTHING });
    }
}
