//! Diffuse irradiance from nine spherical-harmonic coefficients (bands 0 to 2,
//! Ramamoorthi and Hanrahan): `E(n)` for every normal from one projection of the
//! environment, so the ambient part of `L_d` can be `base · E(n) / π` instead of a
//! constant. The shaders receive [`irradiance_coefficients`] and evaluate the same basis
//! (`shaders/reflect.wgsl`).

use crate::cube::{Face, face_uv_to_dir};
use crate::mips::MipChain;
use glam::{Vec2, Vec3};

/// Largest face size projected: bands 0 to 2 are far smoother than a 64² face.
pub const SH_PROJECTION_SIZE: u32 = 64;

/// The nine real spherical harmonics of bands 0 to 2 at unit direction `d`.
pub fn sh9_basis(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282_095,
        0.488_603 * y,
        0.488_603 * z,
        0.488_603 * x,
        1.092_548 * x * y,
        1.092_548 * y * z,
        0.315_392 * (3.0 * z * z - 1.0),
        1.092_548 * x * z,
        0.546_274 * (x * x - y * y),
    ]
}

/// The band of each coefficient, for the convolution weights.
const SH_BAND: [usize; 9] = [0, 1, 1, 1, 2, 2, 2, 2, 2];

/// Project the environment's radiance (in world directions) onto the nine harmonics:
/// `L_lm = ∫ L(ω) Y_lm(ω) dω`, summed over the texels of the first mip level no larger
/// than [`SH_PROJECTION_SIZE`] a face, each weighted by its solid angle.
pub fn project_sh9(env: &MipChain) -> [Vec3; 9] {
    let level = (0..env.len()).find(|&l| env.size(l) <= SH_PROJECTION_SIZE).unwrap_or(0);
    let n = env.size(level);
    let mut out = [Vec3::ZERO; 9];
    for face in Face::ALL {
        for y in 0..n {
            for x in 0..n {
                let uv = Vec2::new((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
                let c = face_uv_to_dir(face, uv);
                let st = uv * 2.0 - 1.0;
                // dω of a texel on the unit cube's face, seen from the centre.
                let d_omega = 4.0 / (n * n) as f32 / (1.0 + st.length_squared()).powf(1.5);
                let radiance = env.texel(level, face, x, y);
                let world = crate::cube::cube_to_world(c.normalize());
                for (k, y_lm) in sh9_basis(world).into_iter().enumerate() {
                    out[k] += radiance * (y_lm * d_omega);
                }
            }
        }
    }
    out
}

/// The coefficients the shaders use: `L_lm · Â_l / π`, so that `Σ c_lm Y_lm(n)` is the
/// Lambertian `E(n) / π` (Â = π, 2π/3, π/4 for bands 0, 1, 2).
pub fn irradiance_coefficients(sh: &[Vec3; 9]) -> [Vec3; 9] {
    let a = [1.0, 2.0 / 3.0, 0.25];
    std::array::from_fn(|k| sh[k] * a[SH_BAND[k]])
}

/// `E(n) / π` for unit world normal `n`, from [`irradiance_coefficients`].
pub fn irradiance_over_pi(coefficients: &[Vec3; 9], n: Vec3) -> Vec3 {
    sh9_basis(n).into_iter().zip(coefficients).map(|(y, c)| *c * y).sum::<Vec3>().max(Vec3::ZERO)
}
