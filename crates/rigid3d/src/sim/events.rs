//! The events of a step: contact groups lifting off and touching down, the
//! axle reaching its stop, the overturn.

use overturn_model::{End, Side};

use super::{ContactEvent, Simulation};
use crate::terrain::Terrain;

/// Largest number of contact groups tracked for events.
pub(super) const MAX_GROUPS: usize = 8;
/// Largest number of events kept.
const MAX_EVENTS: usize = 10_000;

impl<T: Terrain> Simulation<T> {
    /// Keep `event` unless [`MAX_EVENTS`] are kept already.
    #[inline]
    pub(super) fn record(&mut self, event: ContactEvent) {
        if self.events.len() < MAX_EVENTS {
            self.events.push(event);
        }
    }

    /// The axle stop engaged at this step (`was`: it was engaged at the last).
    #[inline]
    pub(super) fn note_stop(&mut self, was: bool) {
        if !was {
            self.record(ContactEvent::StopReached {
                time_s: self.time,
                angle: self.phi,
            });
        }
    }

    /// Groups that lost or took load, and the overturn, after the step's forces.
    #[inline(never)]
    pub(super) fn detect_events(&mut self) {
        let ng = self.model.groups.len().min(MAX_GROUPS);
        let mut loaded = [false; MAX_GROUPS];
        for (c, p) in self.contacts.iter().zip(&self.model.contacts) {
            if c.normal_force > 0.0 && p.group < MAX_GROUPS {
                loaded[p.group] = true;
            }
        }
        for (g, &l) in loaded.iter().enumerate().take(ng) {
            if l != self.group_loaded[g] {
                self.record(if l {
                    ContactEvent::GroupTouch {
                        time_s: self.time,
                        group: g,
                    }
                } else {
                    ContactEvent::GroupLift {
                        time_s: self.time,
                        group: g,
                    }
                });
            }
        }
        self.group_loaded[..ng].copy_from_slice(&loaded[..ng]);
        if !self.overturned && self.lifted_side_clear() {
            self.overturned = true;
            self.record(ContactEvent::Overturn { time_s: self.time });
        }
    }

    /// Is every contact of one side (left, right) or end (front, rear) clear
    /// of the ground by more than a quarter of the track width (about 15° of
    /// roll about the other side)?
    fn lifted_side_clear(&self) -> bool {
        let clear = self.overturn_clearance;
        let mut side_min = [f64::INFINITY; 4];
        for (c, p) in self.contacts.iter().zip(&self.model.contacts) {
            let s = match p.side {
                Side::Right => 0,
                Side::Left => 1,
            };
            let e = match p.end {
                End::Rear => 2,
                End::Front => 3,
            };
            side_min[s] = side_min[s].min(c.gap);
            side_min[e] = side_min[e].min(c.gap);
        }
        side_min.iter().any(|&g| g > clear)
    }

    /// Smallest gap of the contacts on one side, m.
    pub fn side_clearance(&self, side: Side) -> f64 {
        self.contacts
            .iter()
            .zip(&self.model.contacts)
            .filter(|(_, p)| p.side == side)
            .map(|(c, _)| c.gap)
            .fold(f64::INFINITY, f64::min)
    }
}
