//! The Scene section: what stands on the plane, how finely it is cut into
//! triangles, and a model's crease angle.

use super::names::subject_name;
use super::widgets::row;
use crate::app::shared::Shared;
use crate::scene::subject::{Subject, set_subject};
use crate::scene::{MeshSource, Normals, Scene};

pub fn scene_ui(ui: &mut egui::Ui, shared: &mut Shared, obj_path: &mut String) {
    let current = Subject::of(&shared.scene);
    ui.horizontal(|ui| {
        ui.label("Object").on_hover_text("What stands on the plane");
        for subject in [Subject::Cube, Subject::Sphere, Subject::Torus] {
            let selected = current.as_ref() == Some(&subject);
            if ui
                .selectable_label(selected, subject_name(&Some(subject.clone())))
                .clicked()
                && !selected
            {
                set_subject(&mut shared.scene, &subject);
            }
        }
    });
    ui.horizontal(|ui| {
        let field = ui
            .add(
                egui::TextEdit::singleline(obj_path)
                    .hint_text("path/to/model.obj")
                    .desired_width(180.0),
            )
            .on_hover_text(
                "A Wavefront OBJ file to put on the plane, scaled to 2 units and framed",
            );
        let entered = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if (ui
            .button("Load OBJ")
            .on_hover_text("Loads the model typed on the left")
            .clicked()
            || entered)
            && !obj_path.trim().is_empty()
        {
            set_subject(&mut shared.scene, &Subject::Obj(obj_path.trim().into()));
        }
    });
    for object in &mut shared.scene.objects {
        let tooltip = "Subdivisions: more triangles approximate the surface better, and cost more";
        match &mut object.mesh {
            MeshSource::Cube { tessellation } | MeshSource::Plane { tessellation, .. } => {
                ui.add(
                    egui::Slider::new(tessellation, 1..=128)
                        .text(format!("{} tessellation", object.name)),
                )
                .on_hover_text(tooltip);
            }
            MeshSource::Sphere { tessellation } => {
                ui.add(
                    egui::Slider::new(tessellation, 2..=256)
                        .text(format!("{} tessellation", object.name)),
                )
                .on_hover_text(tooltip);
            }
            MeshSource::Torus { tessellation, .. } => {
                ui.add(
                    egui::Slider::new(tessellation, 3..=256)
                        .text(format!("{} tessellation", object.name)),
                )
                .on_hover_text(tooltip);
            }
            MeshSource::Obj { path, .. } => {
                ui.label(format!("{}: {}", object.name, path.display()));
            }
        }
    }
    normals_ui(ui, &mut shared.scene);
}

/// One crease-angle control per model file, for all the objects cut from
/// it: a model's parts share its normals, which are made over the whole.
fn normals_ui(ui: &mut egui::Ui, scene: &mut Scene) {
    let mut models: Vec<(std::path::PathBuf, Normals)> = Vec::new();
    for object in &scene.objects {
        if let MeshSource::Obj { path, normals, .. } = &object.mesh
            && !models.iter().any(|(p, _)| p == path)
        {
            models.push((path.clone(), *normals));
        }
    }
    for (path, mut normals) in models {
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let tooltip = "Crease angle, in degrees (0 to 180): smooth normals are made where the \
                       file has none (or with Recompute), averaged across every edge whose two \
                       faces meet at no more than this angle; past it the edge stays sharp. 0 \
                       shows every face flat, 180 smooths everywhere; 30 keeps a machined \
                       part's edges.";
        let before = normals;
        row(ui, &format!("{name} crease"), tooltip, |ui, label| {
            ui.add(
                egui::Slider::new(&mut normals.crease_deg, 0.0..=180.0)
                    .suffix("°")
                    .step_by(1.0),
            )
            .labelled_by(label)
            .on_hover_text(tooltip);
            ui.checkbox(&mut normals.recompute, "Recompute")
                .on_hover_text("Make the normals from the faces even where the file has its own");
        });
        if normals != before {
            for object in &mut scene.objects {
                if let MeshSource::Obj {
                    path: p,
                    normals: n,
                    ..
                } = &mut object.mesh
                    && *p == path
                {
                    *n = normals;
                }
            }
        }
    }
}
