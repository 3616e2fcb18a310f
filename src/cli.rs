//! The command line: `shadelab render` draws one frame headlessly.

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand, ValueEnum};

use crate::mesh::{SceneMeshError, SceneMeshes};
use crate::reference::{self, ReferenceError};
use crate::render::{RenderError, Renderer, TargetFormat};
use crate::scene::{MeshSource, Scene, ShadingMode, SpecularModel, Transform};

#[derive(Debug, Parser)]
#[command(
    name = "shadelab",
    version,
    about = "An editor for the Phong and Blinn-Phong lighting models"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render one frame headlessly to a PNG.
    Render(RenderArgs),
}

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// What stands on the plane: the lecture's cube, a sphere, a torus, or an OBJ file.
    #[arg(
        long,
        default_value = "cube-on-plane",
        value_name = "cube-on-plane|sphere|torus|FILE.obj"
    )]
    pub object: String,
    /// Where the lighting model is evaluated.
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// The specular term.
    #[arg(long, value_enum)]
    pub specular: Option<SpecularArg>,
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    #[arg(long, default_value_t = 600)]
    pub height: u32,
    /// Animation time in seconds: where the orbiting lights are.
    #[arg(long, default_value_t = 0.0)]
    pub time: f32,
    /// Render on the CPU reference instead of the GPU.
    #[arg(long)]
    pub cpu: bool,
    /// The PNG to write.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum SpecularArg {
    BlinnPhong,
    Phong,
}

impl From<ShadingArg> for ShadingMode {
    fn from(arg: ShadingArg) -> Self {
        match arg {
            ShadingArg::Flat => Self::Flat,
            ShadingArg::Gouraud => Self::Gouraud,
            ShadingArg::Phong => Self::Phong,
        }
    }
}

impl From<SpecularArg> for SpecularModel {
    fn from(arg: SpecularArg) -> Self {
        match arg {
            SpecularArg::BlinnPhong => Self::BlinnPhong,
            SpecularArg::Phong => Self::Phong,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Mesh(#[from] SceneMeshError),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Reference(#[from] ReferenceError),
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: image::ImageError,
    },
}

/// Index of the object `--object` replaces in the default scene: the cube.
const SUBJECT: usize = 1;

/// The default scene with `object` standing on the plane, framed by the camera.
pub fn scene_with_object(object: &str) -> Result<(Scene, SceneMeshes), SceneMeshError> {
    let mut scene = Scene::default();
    let subject = &mut scene.objects[SUBJECT];
    let framed = match object {
        "cube-on-plane" | "cube" => false,
        "sphere" => {
            subject.name = "sphere".into();
            subject.mesh = MeshSource::Sphere { tessellation: 32 };
            subject.transform = Transform::at(glam::Vec3::Y);
            false
        }
        "torus" => {
            subject.name = "torus".into();
            subject.mesh = MeshSource::Torus {
                major_radius: 1.0,
                minor_radius: 0.35,
                tessellation: 32,
            };
            subject.transform = Transform::at(glam::Vec3::Y * 0.35);
            false
        }
        path => {
            subject.name = Path::new(path)
                .file_stem()
                .map_or_else(|| path.to_owned(), |s| s.to_string_lossy().into_owned());
            subject.mesh = MeshSource::Obj { path: path.into() };
            true
        }
    };
    let meshes = SceneMeshes::build(&scene)?;
    if framed {
        let (min, max) = meshes.0[SUBJECT].bounds();
        let subject = &mut scene.objects[SUBJECT];
        subject.transform = rest_on_plane(min, max);
        let world = subject.transform.world_from_local();
        let (min, max) = (world.transform_point3(min), world.transform_point3(max));
        scene.camera.frame(min, max);
    }
    Ok((scene, meshes))
}

/// Scales a model uniformly to 2 units across its largest extent and sets it
/// on the plane (y = 0), centred.
fn rest_on_plane(min: glam::Vec3, max: glam::Vec3) -> Transform {
    let scale = 2.0 / (max - min).max_element().max(f32::MIN_POSITIVE);
    let center = (min + max) * 0.5;
    Transform {
        translation: glam::Vec3::new(-center.x, -min.y, -center.z) * scale,
        rotation_deg: glam::Vec3::ZERO,
        scale: glam::Vec3::splat(scale),
    }
}

/// Runs `shadelab render`; returns a line saying what was used.
pub fn render(args: &RenderArgs) -> Result<String, CliError> {
    let (mut scene, meshes) = scene_with_object(&args.object)?;
    if let Some(shading) = args.shading {
        scene.shading = shading.into();
    }
    if let Some(specular) = args.specular {
        scene.specular_model = specular.into();
    }
    let (image, used) = if args.cpu {
        let image = reference::render(&scene, &meshes, args.time, args.width, args.height)?;
        (image.to_rgba8(), "cpu reference".to_owned())
    } else {
        let mut renderer = Renderer::new_headless()?;
        let target = renderer.create_target(args.width, args.height, TargetFormat::Rgba8)?;
        renderer.render(&scene, &meshes, args.time, &target)?;
        (
            renderer.read_rgba8(&target)?,
            renderer.adapter_description(),
        )
    };
    image.save(&args.out).map_err(|source| CliError::Write {
        path: args.out.clone(),
        source,
    })?;
    Ok(format!(
        "rendered {}×{} {:?} shading, {:?} specular, {} triangles at t = {} s on {used} -> {}",
        args.width,
        args.height,
        scene.shading,
        scene.specular_model,
        meshes.triangle_count(),
        args.time,
        args.out.display()
    ))
}
