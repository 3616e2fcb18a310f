//! Undo and redo: one step per gesture (a whole slider drag, one typed
//! value), not per frame. The camera is left out: orbiting is navigation,
//! not an edit.

use crate::scene::Scene;

/// How many steps are kept.
const DEPTH: usize = 256;

/// What undo steps through: edits, and navigation that is kept through an
/// undo and is no step of its own (the camera).
pub trait Snapshot: Clone + PartialEq {
    /// Takes `from`'s navigation in place of its own.
    fn navigate_as(&mut self, from: &Self);
}

impl Snapshot for Scene {
    fn navigate_as(&mut self, from: &Self) {
        self.camera = from.camera.clone();
    }
}

pub struct History<S> {
    undo: Vec<S>,
    redo: Vec<S>,
    /// The state from before the gesture in progress.
    pending: Option<S>,
}

impl<S> Default for History<S> {
    fn default() -> Self {
        Self {
            undo: Vec::new(),
            redo: Vec::new(),
            pending: None,
        }
    }
}

/// Whether two states differ in anything but their navigation.
fn edited<S: Snapshot>(a: &S, b: &S) -> bool {
    let mut b = b.clone();
    b.navigate_as(a);
    *a != b
}

impl<S: Snapshot> History<S> {
    /// Records a frame: `before` is the scene at its start, `now` at its end;
    /// while `gesture_active`, changes gather into one step.
    pub fn track(&mut self, before: &S, now: &S, gesture_active: bool) {
        if self.pending.is_none() && edited(before, now) {
            self.pending = Some(before.clone());
        }
        if !gesture_active {
            self.commit(now);
        }
    }

    fn commit(&mut self, now: &S) {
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

    /// Steps `scene` back one edit, keeping its navigation. Returns whether it did.
    pub fn undo(&mut self, scene: &mut S) -> bool {
        self.commit(scene);
        let Some(previous) = self.undo.pop() else {
            return false;
        };
        self.redo
            .push(std::mem::replace(scene, with_camera(previous, scene)));
        true
    }

    /// Steps `scene` forward one undone edit, keeping its navigation.
    pub fn redo(&mut self, scene: &mut S) -> bool {
        let Some(next) = self.redo.pop() else {
            return false;
        };
        self.undo
            .push(std::mem::replace(scene, with_camera(next, scene)));
        true
    }
}

fn with_camera<S: Snapshot>(mut state: S, navigation_from: &S) -> S {
    state.navigate_as(navigation_from);
    state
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
