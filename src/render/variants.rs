//! Pipeline variants: the shader each draw needs, keyed by what its lights
//! and material use and by the scene's choices that steer the shader's
//! control flow (the specular model, the term view, the encoding), built on
//! demand and cached (WGSL override constants in mesh.wgsl). The generic key
//! keeps every feature.

use std::sync::Arc;

use crate::mesh::Mesh;
use crate::scene::{Material, OutputEncoding, Scene, ShadingMode, SpecularModel, TermView};
use crate::shading::{LightGeometry, ShadingLight};

use super::gpu_types::{encoding_code, specular_model_code, terms_code};
use super::target::TargetFormat;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    pub shading: ShadingMode,
    pub format: TargetFormat,
    pub specular_model: SpecularModel,
    pub terms: TermView,
    pub encoding: OutputEncoding,
    pub directional: bool,
    pub positional: bool,
    pub spot: bool,
    pub attenuation: bool,
    pub specular: bool,
    pub vertex_colors: bool,
}

impl PipelineKey {
    /// The generic path for `scene` drawn in `shading`: every feature
    /// compiled in.
    pub fn generic(scene: &Scene, shading: ShadingMode, format: TargetFormat) -> Self {
        Self {
            shading,
            format,
            specular_model: scene.specular_model,
            terms: scene.view,
            encoding: scene.encoding,
            directional: true,
            positional: true,
            spot: true,
            attenuation: true,
            specular: true,
            vertex_colors: true,
        }
    }

    /// What one draw needs: the kinds among its lights, whether any of
    /// them attenuates (anything but kc = 1, kl = kq = 0, where att is
    /// exactly 1), specular only where Ks ≠ 0, vertex colors only where
    /// the material uses them and the mesh has them.
    pub fn specialized(
        scene: &Scene,
        shading: ShadingMode,
        format: TargetFormat,
        lights: impl Iterator<Item = ShadingLight>,
        material: &Material,
        mesh: &Arc<Mesh>,
    ) -> Self {
        let mut key = Self {
            directional: false,
            positional: false,
            spot: false,
            attenuation: false,
            specular: material.specular.max_element() > 0.0,
            vertex_colors: material.use_vertex_colors && mesh.colors.is_some(),
            ..Self::generic(scene, shading, format)
        };
        for light in lights {
            match light.geometry {
                LightGeometry::Directional { .. } => key.directional = true,
                LightGeometry::Point { .. } => key.positional = true,
                LightGeometry::Spot { .. } => {
                    key.positional = true;
                    key.spot = true;
                }
            }
            if !matches!(light.geometry, LightGeometry::Directional { .. })
                && (light.kc, light.kl, light.kq) != (1.0, 0.0, 0.0)
            {
                key.attenuation = true;
            }
        }
        key
    }

    /// The override constants of mesh.wgsl for this key.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let flag = |on: bool| if on { 1.0 } else { 0.0 };
        vec![
            ("HAS_DIRECTIONAL", flag(self.directional)),
            ("HAS_POSITIONAL", flag(self.positional)),
            ("HAS_SPOT", flag(self.spot)),
            ("HAS_ATTENUATION", flag(self.attenuation)),
            ("HAS_SPECULAR", flag(self.specular)),
            ("HAS_VERTEX_COLORS", flag(self.vertex_colors)),
            (
                "SPECULAR_MODEL",
                f64::from(specular_model_code(self.specular_model)),
            ),
            ("TERMS", f64::from(terms_code(self.terms))),
            ("ENCODING", f64::from(encoding_code(self.encoding))),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Light;
    use glam::Vec3;

    #[test]
    fn a_key_holds_only_what_the_draw_uses() {
        let mesh = Arc::new(crate::mesh::cube(1).expect("a unit cube"));
        let point =
            ShadingLight::from_light(&Light::point(Vec3::Y, Vec3::ONE), 0.0).expect("enabled");
        let matte = Material {
            specular: Vec3::ZERO,
            use_vertex_colors: true,
            ..Material::default()
        };
        let phong = Scene {
            specular_model: SpecularModel::Phong,
            ..Scene::default()
        };
        let key = PipelineKey::specialized(
            &phong,
            ShadingMode::Phong,
            TargetFormat::Rgba8,
            [point].into_iter(),
            &matte,
            &mesh,
        );
        assert!(key.positional && !key.directional && !key.spot);
        assert!(!key.attenuation, "kc = 1, kl = kq = 0");
        assert!(
            !key.specular && !key.vertex_colors,
            "Ks = 0; the cube has no colors"
        );
        let mut spot = Light::spot(Vec3::Y, -Vec3::Y, 10.0, 20.0, Vec3::ONE);
        spot.kq = 0.5;
        let spot = ShadingLight::from_light(&spot, 0.0).expect("enabled");
        let key = PipelineKey::specialized(
            &Scene::default(),
            ShadingMode::Flat,
            TargetFormat::Rgba8,
            [spot].into_iter(),
            &Material::default(),
            &mesh,
        );
        assert!(key.spot && key.attenuation && key.specular);
        assert_eq!(key.constants()[6], ("SPECULAR_MODEL", 0.0));
        assert_eq!(key.constants()[8], ("ENCODING", 0.0));
    }
}
