//! A controller that replays a current schedule through the safety clamp: the bound's
//! schedule run by the ordinary closed loop of [`crate::sim`].

use mre_control::{Command, Controller, Diagnostics, Measurement};
use mre_model::Isolator;

/// Replays one commanded current per control period, clamped as every controller's.
#[derive(Debug, Clone)]
pub struct Replay {
    schedule: Vec<f64>,
    isolator: Isolator<f64>,
    next: usize,
}

impl Replay {
    /// Replays `schedule` (A, one per control period) with the clamp of `isolator`; after its
    /// end the last current is held.
    pub fn new(schedule: Vec<f64>, isolator: Isolator<f64>) -> Self {
        Self {
            schedule,
            isolator,
            next: 0,
        }
    }
}

impl<const N: usize> Controller<f64, N> for Replay {
    fn name(&self) -> &'static str {
        "replay"
    }

    fn step(&mut self, m: &Measurement<f64, N>) -> Command<f64> {
        let wanted = self
            .schedule
            .get(self.next)
            .or(self.schedule.last())
            .copied()
            .unwrap_or(0.0);
        self.next += 1;
        let current = self.isolator.clamp_current(m.state.x[0], wanted);
        Command {
            current,
            force_desired: None,
            diag: Diagnostics {
                clamped: current < wanted,
                ..Diagnostics::default()
            },
        }
    }

    fn reset(&mut self) {
        self.next = 0;
    }
}
