//! Undo and redo: one step per gesture (a whole slider drag, one typed
//! value), not per frame. The camera is left out: orbiting is navigation,
//! not an edit.

use crate::scene::Scene;

/// How many steps are kept.
const DEPTH: usize = 256;

#[derive(Default)]
pub struct History {
    undo: Vec<Scene>,
    redo: Vec<Scene>,
    /// The scene from before the gesture in progress.
    pending: Option<Scene>,
}

/// Whether two scenes differ in anything but the camera.
fn edited(a: &Scene, b: &Scene) -> bool {
    let mut b = b.clone();
    b.camera = a.camera.clone();
    *a != b
}

impl History {
    /// Records a frame: `before` is the scene at its start, `now` at its end;
    /// while `gesture_active`, changes gather into one step.
    pub fn track(&mut self, before: &Scene, now: &Scene, gesture_active: bool) {
        if self.pending.is_none() && edited(before, now) {
            self.pending = Some(before.clone());
        }
        if !gesture_active {
            self.commit(now);
        }
    }

    fn commit(&mut self, now: &Scene) {
        if let Some(start) = self.pending.take()
            && edited(&start, now)
        {
            self.undo.push(start);
            if self.undo.len() > DEPTH {
                self.undo.remove(0);
            }
            self.redo.clear();
        }
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty() || self.pending.is_some()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Steps `scene` back one edit, keeping its camera. Returns whether it did.
    pub fn undo(&mut self, scene: &mut Scene) -> bool {
        self.commit(scene);
        let Some(previous) = self.undo.pop() else {
            return false;
        };
        self.redo
            .push(std::mem::replace(scene, with_camera(previous, scene)));
        true
    }

    /// Steps `scene` forward one undone edit, keeping its camera.
    pub fn redo(&mut self, scene: &mut Scene) -> bool {
        let Some(next) = self.redo.pop() else {
            return false;
        };
        self.undo
            .push(std::mem::replace(scene, with_camera(next, scene)));
        true
    }
}

fn with_camera(mut scene: Scene, camera_from: &Scene) -> Scene {
    scene.camera = camera_from.camera.clone();
    scene
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_shininess(s: f32) -> Scene {
        let mut scene = Scene::default();
        scene.objects[1].material.shininess = s;
        scene
    }

    #[test]
    fn a_gesture_is_one_step() {
        let mut history = History::default();
        let mut scene = with_shininess(10.0);
        for s in [11.0, 12.0, 13.0] {
            let before = scene.clone();
            scene = with_shininess(s);
            history.track(&before, &scene, true);
        }
        history.track(&scene.clone(), &scene, false);
        assert!(history.undo(&mut scene));
        assert_eq!(scene.objects[1].material.shininess, 10.0);
        assert!(!history.undo(&mut scene));
        assert!(history.redo(&mut scene));
        assert_eq!(scene.objects[1].material.shininess, 13.0);
    }

    #[test]
    fn camera_moves_are_not_steps_and_survive_undo() {
        let mut history = History::default();
        let mut scene = with_shininess(10.0);
        let before = scene.clone();
        scene = with_shininess(20.0);
        history.track(&before, &scene, false);
        let before = scene.clone();
        scene.camera.yaw_deg += 40.0;
        history.track(&before, &scene, false);
        let yaw = scene.camera.yaw_deg;
        assert!(history.undo(&mut scene));
        assert_eq!(
            (scene.objects[1].material.shininess, scene.camera.yaw_deg),
            (10.0, yaw)
        );
        assert!(!history.can_undo());
    }

    #[test]
    fn a_new_edit_clears_redo() {
        let mut history = History::default();
        let mut scene = with_shininess(1.0);
        let before = scene.clone();
        scene = with_shininess(2.0);
        history.track(&before, &scene, false);
        history.undo(&mut scene);
        let before = scene.clone();
        scene = with_shininess(3.0);
        history.track(&before, &scene, false);
        assert!(!history.can_redo());
    }
}
