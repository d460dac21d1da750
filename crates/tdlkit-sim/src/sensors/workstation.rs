//! The workstation behind a stereo pair: when frames are grabbed and when their cells reach
//! Detect. The Labmate's "sensory data" were processed on "a on-board SPARC station"
//! (the paper, section 4.2), which takes the profile's `[stereo] period` per frame and
//! delivers each one `latency` after its images were grabbed (docs/simulator.md).
//!
//! Invariants: frames are held in the order of capture, which is also the order in which
//! they fall due (one latency per robot); a delivery hands over the newest due frame and
//! drops the older due ones, as a detector reports its latest frame; frames keep their
//! rate whatever the control tick, the next being due a period after the previous one was.

use std::collections::VecDeque;

use super::GroundCell;
use crate::geom::Pose;
use crate::platform::StereoConfig;

/// A robot's stereo workstation: the next frame's time and the frames not yet delivered.
#[derive(Clone, Debug)]
pub(crate) struct StereoWorkstation {
    /// Time the next frame is due (with a `period`; always due without one).
    next: f64,
    /// Frames grabbed and not yet delivered, oldest first.
    pending: VecDeque<PendingFrame>,
}

/// A stereo frame in the workstation: grabbed, its cells not yet delivered.
#[derive(Clone, Debug)]
pub(crate) struct PendingFrame {
    /// When its cells are delivered.
    pub due: f64,
    /// The odometry when the images were grabbed.
    pub odom: Pose,
    /// Its cells, robot frame at capture.
    pub cells: Vec<GroundCell>,
}

impl StereoWorkstation {
    pub(crate) fn new() -> StereoWorkstation {
        StereoWorkstation {
            next: f64::NEG_INFINITY,
            pending: VecDeque::new(),
        }
    }

    /// When a frame is due at `time`, the time the one after it is due (what
    /// [`StereoWorkstation::grab`] takes); `None` while the workstation is busy.
    pub(crate) fn due(&self, time: f64, cfg: &StereoConfig) -> Option<f64> {
        if time < self.next - 1e-9 {
            return None;
        }
        if cfg.period <= 0.0 {
            return Some(f64::NEG_INFINITY);
        }
        let mut next = self.next.max(time - cfg.period);
        while next <= time + 1e-9 {
            next += cfg.period;
        }
        Some(next)
    }

    /// Takes a grabbed frame, the next being due at `next` (from [`StereoWorkstation::due`]).
    pub(crate) fn grab(&mut self, next: f64, frame: PendingFrame) {
        self.next = next;
        self.pending.push_back(frame);
    }

    /// Loses the frames in the workstation (a failed sensor's).
    pub(crate) fn clear(&mut self) {
        self.pending.clear();
    }

    /// The cells of the newest frame due by `time`, moved from the robot frame at capture
    /// into the one at `odom` by the odometry between the two; left in the frame of capture
    /// without `odom` (no motion compensation). `None` when none is due.
    pub(crate) fn deliver(&mut self, time: f64, odom: Option<&Pose>) -> Option<Vec<GroundCell>> {
        let mut delivered = None;
        while self.pending.front().is_some_and(|f| f.due <= time + 1e-9) {
            delivered = self.pending.pop_front();
        }
        let frame = delivered?;
        let Some(odom) = odom.filter(|&o| *o != frame.odom) else {
            return Some(frame.cells);
        };
        Some(
            frame
                .cells
                .into_iter()
                .map(|c| GroundCell {
                    local: odom.to_local(frame.odom.to_world(c.local)),
                })
                .collect(),
        )
    }
}
