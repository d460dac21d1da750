//! Step 3 of a tick (SPEC §4), the part that talks to the supervisor for one instance:
//! feeding one reported label, and ending an instance with failure (a fault, an exception,
//! an overrun, a start error). The two rounds that order the reports of a tick (terminal
//! events last) are in `Executor::step_world`.

use tdlkit_automata::Status;
use tdlkit_ir::vocabulary::Cause;
use tdlkit_ir::RunStatus;
use tdlkit_sim::{Step, Value};

use super::{Executor, Fault, Kind, Refusal};

impl Executor {
    /// Ends instance `i` with failure: fires the first uncontrollable move of its process
    /// into a failure state from its current local state. Where its process has no such
    /// move (a behaviour raised in a state without a failure exit), the supervisor cannot
    /// express the instance's failure: the run ends with status `failure` and an
    /// `<instance>.error` entry, rather than leaving the instance stuck until the time limit.
    pub(super) fn fail_instance(&mut self, i: u32, cause: Cause, note: String) {
        self.faults.push(Fault {
            t: self.stamp(),
            instance: self.sup.instances()[i as usize].name.clone(),
            note: note.clone(),
            cause,
        });
        let local = self.local_state(i);
        let label = local.and_then(|q| {
            self.slots[i as usize]
                .failure_labels
                .iter()
                .find(|(s, _)| *s == q)
                .map(|(_, l)| l.clone())
        });
        self.slots[i as usize].behaviour.stop();
        self.slots[i as usize].running = false;
        match label.and_then(|l| self.sup.lookup(i, &l)) {
            Some(e) if self.sup.enabled(e) => {
                let _ = self.sup.fire(e);
                self.failure_event = Some(self.sup.alphabet().name(e).to_owned());
                self.failure_cause = Some(cause);
                self.record(e, Kind::Uncontrollable, Some(i), Some(note), Some(cause));
                self.sync();
            }
            _ => {
                let name = format!("{}.error", self.sup.instances()[i as usize].name);
                self.failure_event = Some(name.clone());
                self.failure_cause = Some(cause);
                self.record_named(name, Kind::Unexpected, Some(i), Some(note), Some(cause));
                self.ended = Some(RunStatus::Failure);
            }
        }
    }

    /// Feeds report `label` of running instance `i` (from `step`) to the supervisor, binds
    /// the values of a success, records it (or records it as unexpected). Returns `false`
    /// when the run ends (strict mode); a report of an instance stopped earlier this tick is
    /// void.
    pub(super) fn feed(&mut self, i: u32, label: &str, step: &Step) -> bool {
        if !self.slots[i as usize].running {
            return true;
        }
        let local = self.local_state(i);
        let target_status = local.and_then(|q| {
            self.slots[i as usize]
                .moves
                .iter()
                .find(|(s, l, _)| *s == q && l == label)
                .map(|(_, _, st)| *st)
        });
        match self.sup.report(i, label) {
            Ok(e) => {
                self.record(
                    e,
                    Kind::Uncontrollable,
                    Some(i),
                    step.note.clone(),
                    step.cause,
                );
                match target_status.flatten() {
                    Some(Status::Success) => {
                        let binds = self.sup.instances()[i as usize].binds.clone();
                        for (k, name) in binds.iter().enumerate() {
                            let v = step.values.get(k).cloned().unwrap_or(Value::None);
                            self.env.bind(name, v);
                        }
                    }
                    Some(Status::Failure) => {
                        self.failure_event = Some(self.sup.alphabet().name(e).to_owned());
                        self.failure_cause = step.cause;
                    }
                    _ => {}
                }
                self.sync();
            }
            Err(refusal) => {
                let name = match refusal {
                    Refusal::NotEnabled(e) => self.sup.alphabet().name(e).to_owned(),
                    Refusal::Unknown => {
                        format!("{}.{label}", self.sup.instances()[i as usize].name)
                    }
                };
                self.record_named(
                    name,
                    Kind::Unexpected,
                    Some(i),
                    step.note.clone(),
                    step.cause,
                );
                if self.config.strict {
                    self.ended = Some(RunStatus::Failure);
                    return false;
                }
            }
        }
        true
    }
}
