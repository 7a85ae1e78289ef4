//! Every ꟻLIP limit the test suites compare pictures with, named once, with the
//! measurements that set it. A test that compares two pictures uses one of these, never
//! a literal.

use crate::snapshot::Tolerance;

/// A render against its golden. Renders from one adapter on one machine are
/// bit-identical; other adapters may round and filter differently by a little.
pub const SNAPSHOT: Tolerance = Tolerance { mean: 0.01, p99: 0.15 };

/// The CPU reference against the GPU, for mirror scenes.
///
/// Where they may still differ, all at the pixel scale: the GPU draws a tessellated
/// sphere (64 × 32 quads) where the CPU intersects the exact one, so silhouettes differ
/// by a fraction of a pixel; MSAA shades once a pixel where the CPU shades each of its 4
/// samples; the GPU's level of detail comes from its own derivative hardware, the CPU's
/// from neighbouring rays (`CubeMap::lod`); and LDR texels round to 8 bits at each mip
/// level, HDR ones to half floats. Measured on lavapipe over the builtin sky and debug
/// cubes, Creek and Venice HDR (sphere and cube; three F0 values and no envmap), the worst
/// mean ꟻLIP error was 0.025 and the worst 99th percentile 0.17. The limits keep a margin
/// of about 1.5× for other GPUs' filtering; real mistakes are far above them (a wrong F0
/// or a mirrored environment score several times the limit, which the agreement tests
/// check).
pub const AGREEMENT: Tolerance = Tolerance { mean: 0.04, p99: 0.25 };

/// The CPU reference against the GPU for a mirror with a dynamic cube map.
///
/// Beyond what [`AGREEMENT`] lists: a depth-corrected lookup shows a neighbour's
/// silhouette as a hard edge inside the mirror, which the CPU antialiases (it shades each
/// of the 4 samples) and a GPU does not (under MSAA it shades once a pixel inside a
/// triangle). Measured on lavapipe at 256x144: p99 0.30 for the cube in `room-mirror`,
/// 0.18 for the neighbour in `two-spheres`, means 0.019-0.021.
pub const DYNAMIC_AGREEMENT: Tolerance = Tolerance { mean: 0.04, p99: 0.36 };

/// The CPU reference against the GPU on its GL backend (Mesa llvmpipe): GL's derivatives
/// and filtering differ more from the CPU's than Vulkan's (p99 measured up to ~0.31), so
/// the percentile has more room; the mean is [`AGREEMENT`]'s.
pub const GL_AGREEMENT: Tolerance = Tolerance { mean: 0.04, p99: 0.4 };

/// The CPU reference against the GPU for rough surfaces, on the object's region only.
///
/// Beyond what [`AGREEMENT`] lists, the GPU stores an LDR environment's prefiltered chain
/// in 8-bit sRGB where the CPU keeps floats, and samples it with its own trilinear filter.
/// Measured on lavapipe: on the 8-bit built-in sky the GPU comes out about one code darker
/// over the whole smooth lobe (mean ꟻLIP up to 0.047, p99 up to 0.076); on the Venice HDR
/// the worst mean is 0.015 and the worst 99th percentile 0.136, at the rim of the moderate
/// sphere. A wrong roughness (0.5 rendered, 0.25 expected) scores 0.18 and 0.50, far
/// outside, as the test checks.
pub const ROUGH_AGREEMENT: Tolerance = Tolerance { mean: 0.06, p99: 0.2 };

/// The CPU reference against the GPU for transmissive objects (glass, water, diamond,
/// thin shells, absorption, dispersion).
///
/// Beyond what [`AGREEMENT`] lists, light refracted through a solid jumps where an inner
/// ray crosses an edge of the cube or turns to total internal reflection: the picture
/// has sharp lines there, a GPU picks each lookup's level of detail from its 2 × 2 quad
/// and the CPU from neighbouring rays, so the two blur those lines differently. Measured
/// on lavapipe over the refraction scenes: worst mean 0.023 (rough glass), worst 99th
/// percentile 0.294 (the glass cube in the debug cube, all of it on those lines). Glass
/// rendered where water was expected scores far outside, as the test checks.
pub const REFRACT_AGREEMENT: Tolerance = Tolerance { mean: 0.04, p99: 0.35 };

/// A skybox face seen straight on against its image file: each pixel centre is a texel
/// centre, so only MSAA at the 90° view's rim and rounding differ. A mirrored face scores
/// ~0.3.
pub const FACE_ON_SCREEN: Tolerance = Tolerance { mean: 0.02, p99: 0.3 };
