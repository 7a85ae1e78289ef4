//! Several glTF models in one scene: each placed by its own transform, drawn, traced and
//! inspected as one mesh, the scene's main object.
//!
//! The renderer, the CPU reference and the tracer each know one model (the main object's):
//! the other models of a scene file are put into its space here, once, at load, so all
//! three see every model through the same code, and the tracer's BVH holds them all. Each
//! keeps its glTF materials (base colour, texture, metallic, transmission, sidedness); the
//! scene's material settings (F0 preset, roughness, environment mapping) are the main
//! object's, for all of them.

use super::{Model, ModelError, ModelLimits, err, load_model};
use crate::geometry::Transform;
use glam::{Mat3, Mat4, Vec3};
use std::path::{Path, PathBuf};

/// A glTF model file and where it stands in the world.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedModel {
    /// The file.
    pub path: PathBuf,
    /// Its transform in the world.
    pub transform: Transform,
}

/// Bytes a model holds: its vertices, indices and textures.
pub fn model_bytes(m: &Model) -> u64 {
    let vertices: u64 =
        m.primitives.iter().map(|p| p.positions.len() as u64 * 32 + p.indices.len() as u64 * 4).sum();
    let textures: u64 = m.textures.iter().map(|t| t.image.as_raw().len() as u64).sum();
    vertices + textures
}

/// Put `part` (placed by `part_at` in the world) into `main`'s space (placed by `main_at`):
/// its vertices and normals moved, its textures appended, the bounds grown.
pub fn merge(main: &mut Model, main_at: &Transform, part: Model, part_at: &Transform) {
    // World → main's space after part's space → world. Scales are positive and rotations
    // proper (Transform::validate), so the winding, and with it each front face, stays.
    let m: Mat4 = main_at.matrix().inverse() * part_at.matrix();
    let normal = Mat3::from_mat4(m).inverse().transpose();
    let offset = main.textures.len();
    main.textures.extend(part.textures);
    for mut p in part.primitives {
        for v in &mut p.positions {
            *v = m.transform_point3(Vec3::from_array(*v)).to_array();
        }
        for n in &mut p.normals {
            *n = (normal * Vec3::from_array(*n)).normalize_or_zero().to_array();
        }
        p.material.texture = p.material.texture.map(|t| t + offset);
        for v in &p.positions {
            let v = Vec3::from_array(*v);
            main.bounds = (main.bounds.0.min(v), main.bounds.1.max(v));
        }
        main.primitives.push(p);
    }
    main.warnings.extend(part.warnings.into_iter().map(|w| format!("{}: {w}", part.label)));
    main.label = format!("{} + {}", main.label, part.label);
}

/// Load the main object's model (`main`, at `main_at`) and every one of `others` into its
/// space. The memory budget and the vertex and triangle caps hold for them all together:
/// each file is loaded with what the ones before it left.
pub fn load_placed(
    (main, main_at): (&Path, &Transform),
    others: &[PlacedModel],
    limits: &ModelLimits,
) -> Result<Model, ModelError> {
    let mut model = load_model(main, limits)?;
    for o in others {
        let left = |total: u64, used: u64| total.saturating_sub(used);
        let vertices = model.vertex_count();
        let triangles = model.triangle_count();
        let rest = ModelLimits {
            memory_budget: left(limits.memory_budget, model_bytes(&model)),
            max_vertices: limits.max_vertices.saturating_sub(vertices),
            max_triangles: limits.max_triangles.saturating_sub(triangles),
            ..limits.clone()
        };
        if rest.memory_budget == 0 || rest.max_vertices == 0 || rest.max_triangles == 0 {
            return Err(err(&o.path, "the models before it take the whole memory budget or vertex cap"));
        }
        let part = load_model(&o.path, &rest)?;
        merge(&mut model, main_at, part, &o.transform);
    }
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::super::{ModelMaterial, ModelPrimitive};
    use super::*;

    fn triangle(label: &str) -> Model {
        Model {
            label: label.into(),
            primitives: vec![ModelPrimitive {
                positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                normals: vec![[0.0, 0.0, 1.0]; 3],
                uvs: vec![[0.0, 0.0]; 3],
                indices: vec![0, 1, 2],
                material: ModelMaterial { texture: Some(0), ..ModelMaterial::default() },
            }],
            textures: vec![super::super::ModelTexture {
                image: std::sync::Arc::new(image::RgbaImage::new(1, 1)),
                wrap: [super::super::Wrap::Repeat; 2],
            }],
            bounds: (Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)),
            warnings: vec![],
        }
    }

    #[test]
    fn a_placed_model_lands_where_its_transform_puts_it_in_the_main_models_space() {
        let mut main = triangle("a.glb");
        let main_at = Transform {
            translation: Vec3::new(0.0, 1.0, 0.0),
            scale: Vec3::splat(2.0),
            ..Default::default()
        };
        let part_at = Transform {
            translation: Vec3::new(5.0, 1.0, 0.0),
            rotation: glam::Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
            ..Default::default()
        };
        merge(&mut main, &main_at, triangle("b.glb"), &part_at);
        assert_eq!(
            (main.primitives.len(), main.textures.len(), main.label.as_str()),
            (2, 2, "a.glb + b.glb")
        );
        let p = &main.primitives[1];
        assert_eq!(p.material.texture, Some(1), "the part's texture index follows its texture");
        // Each of the part's vertices, seen through the main object's transform, is where
        // the part's own transform puts it in the world.
        for (v, original) in p.positions.iter().zip(&triangle("b").primitives[0].positions) {
            let world = main_at.matrix().transform_point3(Vec3::from_array(*v));
            let want = part_at.matrix().transform_point3(Vec3::from_array(*original));
            assert!((world - want).length() < 1e-5, "{world} against {want}");
        }
        // Its normal turned with it (+z about y by 90° is +x), still a unit vector.
        let n = Vec3::from_array(p.normals[0]);
        assert!((n - Vec3::X).length() < 1e-5, "{n}");
        // The bounds hold both.
        let far = main_at.matrix().inverse().transform_point3(Vec3::new(5.0, 2.0, 0.0));
        assert!(main.bounds.1.x >= far.x - 1e-5 && main.bounds.0.x <= 0.0, "{:?}", main.bounds);
    }
}
