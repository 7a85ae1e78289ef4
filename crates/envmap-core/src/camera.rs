//! The orbit camera, and the ray through each pixel.
//!
//! World convention: right-handed, +Y up. At yaw 0 and pitch 0 the camera sits on +Z of
//! its target and looks down −Z. Positive yaw swings it towards +X (counter-clockwise
//! seen from above); positive pitch lifts it above the target.
//!
//! Projection matrices use wgpu's clip space: depth in `[0, 1]`, NDC y up, framebuffer
//! row 0 at the top.

use crate::params::{ParamError, check_range};
use glam::{Mat4, Vec2, Vec3, Vec4Swizzles};
use serde::{Deserialize, Serialize};

/// A camera that orbits a target point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct OrbitCamera {
    /// Degrees about +Y; 0 puts the eye on the target's +Z side.
    pub yaw_deg: f32,
    /// Degrees above the target's horizontal plane, within ±[`OrbitCamera::MAX_PITCH`]
    /// (±90 looks straight down or up).
    pub pitch_deg: f32,
    /// Eye-to-target distance, > 0.
    pub distance: f32,
    /// The point looked at.
    pub target: Vec3,
    /// Field of view in degrees across the image's shorter side (vertically for
    /// landscape images, horizontally for portrait ones), in [1, 179].
    pub fov_y_deg: f32,
    /// Near clip distance, > 0.
    pub near: f32,
    /// Far clip distance, > near.
    pub far: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera {
            yaw_deg: 25.0,
            pitch_deg: 18.0,
            distance: 3.4,
            target: Vec3::ZERO,
            fov_y_deg: 50.0,
            near: 0.05,
            far: 100.0,
        }
    }
}

impl OrbitCamera {
    /// Pitch stops at the poles; the view basis stays defined there (see [`OrbitCamera::view`]).
    pub const MAX_PITCH: f32 = 90.0;

    /// Check every field.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("yaw", "a finite number of degrees", self.yaw_deg, f32::MIN, f32::MAX)?;
        check_range(
            "pitch",
            "a number of degrees in [-90, 90]",
            self.pitch_deg,
            -Self::MAX_PITCH,
            Self::MAX_PITCH,
        )?;
        check_range("distance", "a number from 1e-4 to 1e6", self.distance, 1e-4, 1e6)?;
        check_range("fov", "a number of degrees in [1, 179]", self.fov_y_deg, 1.0, 179.0)?;
        if !(self.target.is_finite()) {
            return Err(ParamError::new("camera target", "finite", self.target));
        }
        check_range("near", "a number from 1e-6 to 1e6", self.near, 1e-6, 1e6)?;
        if !(self.far.is_finite() && self.far > self.near) {
            return Err(ParamError::new("far", "finite and greater than near", self.far));
        }
        Ok(())
    }

    /// Eye position in world space.
    pub fn eye(&self) -> Vec3 {
        let (yaw, pitch) = (self.yaw_deg.to_radians(), self.pitch_deg.to_radians());
        let offset = Vec3::new(pitch.cos() * yaw.sin(), pitch.sin(), pitch.cos() * yaw.cos());
        self.target + self.distance * offset
    }

    /// World-to-view matrix (right-handed, looking down −Z in view space).
    ///
    /// The basis comes from yaw and pitch directly: "right" is always horizontal,
    /// `(cos yaw, 0, −sin yaw)`, and "up" is right × forward. Below the poles this is
    /// exactly `look_at` with +Y up; at the poles it stays defined, with the top of the
    /// picture pointing away from the eye's yaw side (looking straight up from yaw 0, the
    /// top is +Z, as when tilting one's head back while facing −Z).
    pub fn view(&self) -> Mat4 {
        let (forward, up) = self.basis();
        Mat4::look_to_rh(self.eye(), forward, up)
    }

    /// Unit forward and up vectors of the view.
    pub fn basis(&self) -> (Vec3, Vec3) {
        let (yaw, pitch) = (self.yaw_deg.to_radians(), self.pitch_deg.to_radians());
        let forward = -Vec3::new(pitch.cos() * yaw.sin(), pitch.sin(), pitch.cos() * yaw.cos());
        let right = Vec3::new(yaw.cos(), 0.0, -yaw.sin());
        (forward, right.cross(forward).normalize())
    }

    /// View-to-clip matrix for an image of `aspect` = width / height, depth in `[0, 1]`.
    ///
    /// The field of view spans the shorter side, so a tall, narrow view (a pane of the
    /// viewer's comparison, a phone held upright) still shows the whole object.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        let fov = self.fov_y_deg.to_radians();
        let fov_y = if aspect < 1.0 { 2.0 * ((fov * 0.5).tan() / aspect).atan() } else { fov };
        Mat4::perspective_rh(fov_y, aspect, self.near, self.far)
    }

    /// World-to-clip.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// Orbit by mouse-style deltas in degrees; pitch stays clamped.
    pub fn orbit(&mut self, d_yaw: f32, d_pitch: f32) {
        self.yaw_deg = (self.yaw_deg + d_yaw).rem_euclid(360.0);
        self.pitch_deg = (self.pitch_deg + d_pitch).clamp(-Self::MAX_PITCH, Self::MAX_PITCH);
    }

    /// Multiply the distance by `factor`, staying well within the clip range.
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            // `far` may be close to `near` (it need only be greater): the range never inverts.
            let lo = self.near * 4.0;
            self.distance = (self.distance * factor).clamp(lo, (self.far * 0.5).max(lo));
        }
    }

    /// Frame an object of `radius` around `center` the way the default camera frames the
    /// unit sphere: the same angles, with distance and clip planes scaled by the radius.
    pub fn framing(&self, center: Vec3, radius: f32) -> OrbitCamera {
        let d = OrbitCamera::default();
        let r = if radius.is_finite() && radius > 0.0 { radius } else { 1.0 };
        OrbitCamera { target: center, distance: d.distance * r, near: d.near * r, far: d.far * r, ..*self }
    }

    /// Move the target in the view plane, by fractions of the distance.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let view = self.view();
        let right = view.row(0).xyz();
        let up = view.row(1).xyz();
        self.target += (right * dx + up * dy) * self.distance;
    }
}

/// Per-image data for turning pixels into world rays, computed once per frame.
#[derive(Clone, Copy, Debug)]
pub struct RayGen {
    /// Inverse of the view-projection.
    pub inv_view_proj: Mat4,
    /// Eye position.
    pub eye: Vec3,
    /// Image size in pixels.
    pub size: Vec2,
    /// Unit view direction, and the near and far clip distances along it: a GPU clips
    /// what lies outside them, so the reference does too ([`RayGen::clip_range`]).
    pub forward: Vec3,
    /// Near clip distance.
    pub near: f32,
    /// Far clip distance.
    pub far: f32,
}

impl RayGen {
    /// Prepare ray generation for an image of `width × height`.
    pub fn new(camera: &OrbitCamera, width: u32, height: u32) -> Self {
        let aspect = width as f32 / height.max(1) as f32;
        RayGen {
            inv_view_proj: camera.view_proj(aspect).inverse(),
            eye: camera.eye(),
            size: Vec2::new(width as f32, height as f32),
            forward: camera.basis().0,
            near: camera.near,
            far: camera.far,
        }
    }

    /// Rays for `face` of a cube map of `size` captured at `centre` ([`crate::cube::face_camera`]).
    pub fn for_face(
        face: crate::Face,
        centre: Vec3,
        to_env: glam::Mat3,
        near: f32,
        far: f32,
        size: u32,
    ) -> Self {
        let (view_proj, forward) = crate::cube::face_camera(face, centre, to_env, near, far);
        RayGen {
            inv_view_proj: view_proj.inverse(),
            eye: centre,
            size: Vec2::splat(size as f32),
            forward,
            near,
            far,
        }
    }

    /// The distances along the unit ray `dir` from the eye between which a GPU draws: the
    /// clip planes lie at view depths `near` and `far`, and a ray's depth grows as
    /// `t · (dir · forward)`.
    pub fn clip_range(&self, dir: Vec3) -> (f32, f32) {
        let along = dir.dot(self.forward).max(1e-12);
        (self.near / along, self.far / along)
    }

    /// NDC of a framebuffer position (pixel `(px, py)`'s centre is `(px + 0.5, py + 0.5)`).
    pub fn ndc(&self, pos: Vec2) -> Vec2 {
        Vec2::new(2.0 * pos.x / self.size.x - 1.0, 1.0 - 2.0 * pos.y / self.size.y)
    }

    /// The unit world direction through NDC `ndc`: the point on the far plane
    /// (`inverse(view_proj) · (x, y, 1, 1)`, divided by w), seen from the eye. This is
    /// the skybox's ray, and also the primary ray for the objects.
    pub fn dir(&self, ndc: Vec2) -> Vec3 {
        let far = self.inv_view_proj * ndc.extend(1.0).extend(1.0);
        (far.xyz() / far.w - self.eye).normalize()
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn the_clip_range_is_the_gpus_near_and_far_planes_along_a_ray() {
        let camera = OrbitCamera { near: 0.8, far: 50.0, distance: 1.5, ..OrbitCamera::default() };
        let rays = RayGen::new(&camera, 64, 64);
        let (forward, _) = camera.basis();
        assert_eq!(rays.clip_range(forward), (0.8, 50.0));
        // 60° off the view axis the planes are twice as far along the ray.
        let right = forward.cross(camera.basis().1);
        let slanted = (forward * 0.5 + right * 0.75f32.sqrt()).normalize();
        let (n, f) = rays.clip_range(slanted);
        assert!((n - 1.6).abs() < 1e-4 && (f - 100.0).abs() < 1e-2, "{n} {f}");
        // A unit sphere 1.5 ahead, its front at 0.5 cut off by the near plane at 0.8:
        // the ray meets its inside, at the back, as a GPU shows it.
        let sphere = crate::SceneObject::new(crate::Shape::Sphere).prepare().unwrap();
        let (t, _) = sphere.intersect_within(rays.eye, forward, 0.8, 50.0).unwrap();
        assert!((t - 2.5).abs() < 1e-4, "{t}");
        assert!(sphere.intersect_within(rays.eye, forward, 0.8, 2.0).is_none(), "beyond the far plane");
    }

    use super::*;

    #[test]
    fn default_orientation() {
        let cam = OrbitCamera { yaw_deg: 0.0, pitch_deg: 0.0, ..OrbitCamera::default() };
        assert!((cam.eye() - Vec3::new(0.0, 0.0, cam.distance)).length() < 1e-5);
        let rg = RayGen::new(&cam, 64, 64);
        let d = rg.dir(Vec2::ZERO);
        assert!((d - Vec3::NEG_Z).length() < 1e-5, "{d}");
        // Right of the image is world +X, top is world +Y.
        assert!(rg.dir(Vec2::new(0.5, 0.0)).x > 0.1);
        assert!(rg.dir(Vec2::new(0.0, 0.5)).y > 0.1);
        // The top edge of the image is half the vertical fov above the axis.
        let top = rg.dir(Vec2::new(0.0, 1.0));
        let angle = top.angle_between(Vec3::NEG_Z).to_degrees();
        assert!((angle - cam.fov_y_deg / 2.0).abs() < 1e-3, "{angle}");
    }

    #[test]
    fn view_matches_look_at_and_survives_the_poles() {
        for (yaw, pitch) in [(0.0, 0.0), (25.0, 18.0), (-130.0, -40.0), (200.0, 89.0)] {
            let cam = OrbitCamera { yaw_deg: yaw, pitch_deg: pitch, ..OrbitCamera::default() };
            let look_at = Mat4::look_at_rh(cam.eye(), cam.target, Vec3::Y);
            assert!(cam.view().abs_diff_eq(look_at, 1e-4), "yaw {yaw} pitch {pitch}");
        }
        // Straight up from yaw 0: forward +Y, top of the picture +Z.
        let up = OrbitCamera { yaw_deg: 0.0, pitch_deg: -90.0, ..OrbitCamera::default() };
        let (f, u) = up.basis();
        assert!((f - Vec3::Y).length() < 1e-5 && (u - Vec3::Z).length() < 1e-5, "{f} {u}");
        assert!(up.view().is_finite());
        let down = OrbitCamera { pitch_deg: 90.0, ..up };
        let (f, u) = down.basis();
        assert!((f - Vec3::NEG_Y).length() < 1e-5 && (u - Vec3::NEG_Z).length() < 1e-5, "{f} {u}");
    }

    #[test]
    fn yaw_moves_towards_plus_x() {
        let cam = OrbitCamera { yaw_deg: 90.0, pitch_deg: 0.0, ..OrbitCamera::default() };
        assert!((cam.eye() - Vec3::new(cam.distance, 0.0, 0.0)).length() < 1e-5);
    }

    #[test]
    fn field_of_view_spans_the_shorter_side() {
        let cam = OrbitCamera { yaw_deg: 0.0, pitch_deg: 0.0, ..OrbitCamera::default() };
        // Portrait: the right edge is half the fov from the axis.
        let rg = RayGen::new(&cam, 50, 100);
        let right = rg.dir(Vec2::new(1.0, 0.0)).angle_between(Vec3::NEG_Z).to_degrees();
        assert!((right - cam.fov_y_deg / 2.0).abs() < 1e-3, "{right}");
        // Landscape: the top edge is.
        let rg = RayGen::new(&cam, 100, 50);
        let top = rg.dir(Vec2::new(0.0, 1.0)).angle_between(Vec3::NEG_Z).to_degrees();
        assert!((top - cam.fov_y_deg / 2.0).abs() < 1e-3, "{top}");
    }

    #[test]
    fn depth_range_is_zero_to_one() {
        let cam = OrbitCamera::default();
        let vp = cam.view_proj(1.5);
        let fwd = (cam.target - cam.eye()).normalize();
        let near = vp.project_point3(cam.eye() + fwd * cam.near);
        let far = vp.project_point3(cam.eye() + fwd * cam.far);
        assert!(near.z.abs() < 1e-4, "{near}");
        assert!((far.z - 1.0).abs() < 1e-4, "{far}");
    }

    #[test]
    fn validation() {
        assert!(OrbitCamera::default().validate().is_ok());
        for bad in [
            OrbitCamera { pitch_deg: 90.5, ..Default::default() },
            OrbitCamera { distance: 0.0, ..Default::default() },
            OrbitCamera { fov_y_deg: f32::NAN, ..Default::default() },
            OrbitCamera { far: 0.01, ..Default::default() },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }

    /// A review finding of the hardening issue: a remembered camera whose far plane is
    /// just past its near plane passed `validate` and then panicked in `zoom`'s clamp.
    #[test]
    fn zoom_never_panics_on_a_valid_camera() {
        let mut cam = OrbitCamera { near: 1.0, far: 1.5, distance: 3.0, ..Default::default() };
        assert!(cam.validate().is_ok());
        cam.zoom(0.5);
        cam.zoom(10.0);
        assert!(cam.distance.is_finite() && cam.distance >= 4.0);
    }

    #[test]
    fn orbit_clamps_pitch() {
        let mut cam = OrbitCamera::default();
        cam.orbit(400.0, 1000.0);
        assert_eq!(cam.pitch_deg, OrbitCamera::MAX_PITCH);
        assert!((0.0..360.0).contains(&cam.yaw_deg));
        cam.zoom(f32::NAN);
        assert!(cam.distance.is_finite());
    }
}
