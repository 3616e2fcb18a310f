//! The window's clock: wall time between frames, for the animation, and the
//! frame rate the status bar shows.

use std::collections::VecDeque;

/// How far back the frame rate looks, in seconds.
const RATE_WINDOW: f64 = 1.0;

#[derive(Debug, Default)]
pub struct FrameClock {
    /// Input times of the frames of the last [`RATE_WINDOW`], oldest first.
    recent: VecDeque<f64>,
    previous: Option<f64>,
}

impl FrameClock {
    /// A frame starts at `now` (egui's input time, in seconds): returns the
    /// seconds since the previous frame.
    pub fn tick(&mut self, now: f64) -> f32 {
        let dt = self.previous.map_or(0.0, |p| (now - p).max(0.0));
        self.previous = Some(now);
        self.recent.push_back(now);
        while self.recent.front().is_some_and(|&t| t < now - RATE_WINDOW) {
            self.recent.pop_front();
        }
        dt as f32
    }

    /// Frames per second over the last second; `None` when the window was
    /// idle (it renders only on input or animation).
    pub fn fps(&self) -> Option<f32> {
        let (first, last) = (self.recent.front()?, self.recent.back()?);
        let span = last - first;
        (self.recent.len() >= 3 && span > 0.0)
            .then(|| ((self.recent.len() - 1) as f64 / span) as f32)
    }
}

impl FrameClock {
    /// When to draw a frame to keep the rate shown true if nothing else
    /// draws one: just past the window, the rate of a window gone idle is
    /// `None` and reads "idle" (that frame alone leaves it so, and asks for
    /// no other). `None` while the rate already reads idle.
    pub fn refresh_after(&self) -> Option<std::time::Duration> {
        self.fps()
            .map(|_| std::time::Duration::from_secs_f64(RATE_WINDOW * 1.05))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_window_left_alone_draws_one_frame_more_and_reads_idle() {
        let mut clock = FrameClock::default();
        for i in 0..10 {
            clock.tick(f64::from(i) / 10.0);
        }
        let after = clock.refresh_after().expect("a rate to refresh");
        clock.tick(0.9 + after.as_secs_f64());
        assert_eq!(clock.fps(), None);
        assert_eq!(clock.refresh_after(), None, "and asks for no more");
    }

    #[test]
    fn steps_follow_the_input_time_and_the_rate_counts_the_last_second() {
        let mut clock = FrameClock::default();
        assert_eq!(clock.tick(10.0), 0.0, "no step before a previous frame");
        assert_eq!(clock.fps(), None);
        // A slow frame is a long step, whole.
        assert_eq!(clock.tick(10.5), 0.5);
        for i in 1..=30 {
            clock.tick(10.5 + f64::from(i) / 30.0);
        }
        let fps = clock.fps().expect("playing");
        assert!((fps - 30.0).abs() < 0.01, "{fps}");
        clock.tick(20.0);
        assert_eq!(clock.fps(), None, "idle for seconds");
    }
}
