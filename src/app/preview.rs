//! The tree on screen while it grows: every so often (by time, so meshing takes a bounded share
//! of the growth thread) the latest skeleton is meshed as one coarse level and handed to the UI,
//! which shows it until the finished plant replaces it. The meshing itself is
//! `super::plant::mesh_preview`; this module only holds what the growth thread and the UI share.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Least time between two growing previews unless the editor says otherwise.
pub(crate) const PREVIEW_INTERVAL: Duration = Duration::from_millis(750);
/// Preview meshing may take at most this share of the growth thread's time: after a preview that
/// took `t` to mesh, the next waits at least `t × (1 / share − 1)`.
const MAX_PREVIEW_SHARE: f64 = 0.25;
/// Screen height (px) the preview's single level is meshed for: coarse tubes, fewer twigs.
pub(crate) const PREVIEW_SCREEN_HEIGHT_PX: f32 = 800.0;
/// Field of view the preview's level is chosen for (the viewport's, rad).
pub(crate) const PREVIEW_FOV_Y_RAD: f32 = 45f32.to_radians();

/// Where the growth thread leaves its newest preview (a meshed plant) for the UI (one per growth
/// job, so a superseded job's previews land where nobody looks).
pub(crate) struct PreviewSlot<T>(Arc<Mutex<Option<T>>>);

impl<T> Default for PreviewSlot<T> {
    fn default() -> Self {
        Self(Arc::new(Mutex::new(None)))
    }
}

impl<T> Clone for PreviewSlot<T> {
    fn clone(&self) -> Self {
        Self(self.0.clone())
    }
}

impl<T> PreviewSlot<T> {
    /// Replaces any preview not yet taken.
    pub(crate) fn put(&self, m: T) {
        *self.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner()) = Some(m);
    }

    /// The newest preview, once.
    pub(crate) fn take(&self) -> Option<T> {
        self.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner()).take()
    }
}

/// When the next preview is due.
pub(crate) struct PreviewSchedule {
    interval: Duration,
    next_at: Instant,
}

impl PreviewSchedule {
    /// The first preview `interval` from now (`None`: no previews).
    pub(crate) fn new(interval: Option<Duration>) -> Self {
        let interval = interval.unwrap_or(Duration::MAX);
        Self {
            interval,
            next_at: Instant::now().checked_add(interval).unwrap_or_else(far_future),
        }
    }

    /// Whether a preview is due now.
    pub(crate) fn due(&self) -> bool {
        Instant::now() >= self.next_at
    }

    /// A preview took `mesh_secs` to mesh: the next waits the interval, or longer after a slow one.
    pub(crate) fn meshed(&mut self, mesh_secs: f64) {
        let back_off = Duration::from_secs_f64((mesh_secs * (1.0 / MAX_PREVIEW_SHARE - 1.0)).clamp(0.0, 3600.0));
        self.next_at = Instant::now()
            .checked_add(self.interval.max(back_off))
            .unwrap_or_else(far_future);
    }
}

fn far_future() -> Instant {
    Instant::now() + Duration::from_secs(86_400 * 365)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn previews_wait_the_interval_and_back_off_after_slow_meshing() {
        let mut s = PreviewSchedule::new(Some(Duration::ZERO));
        assert!(s.due());
        s.meshed(0.0);
        assert!(s.due(), "a zero interval previews every iteration");
        // A preview that took 10 s waits 30 s before the next (a quarter of the time meshing).
        s.meshed(10.0);
        assert!(!s.due());
        assert!(!PreviewSchedule::new(None).due(), "no previews");
        assert!(!PreviewSchedule::new(Some(Duration::from_secs(60))).due());
    }
}
