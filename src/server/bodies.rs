//! The memory held by the bodies of admitted solves (waiting for a worker or running), bounded: the
//! per-request budget covers a running solve, but up to `--queue` more bodies may wait, and a flood of
//! large requests would otherwise fill the memory before any is solved. A body that does not fit is
//! refused at once (503 `overloaded`, like a full queue); one body always fits when none is held, so
//! any body within `--max-body-bytes` can be solved.

use std::sync::{Arc, Mutex};

/// Bytes of bodies held, and the most that may be.
#[derive(Debug)]
pub struct BodyBytes {
    held: Mutex<usize>,
    max: usize,
}

/// A body's bytes, counted until dropped.
#[derive(Debug)]
pub struct HeldBody {
    gate: Arc<BodyBytes>,
    bytes: usize,
}

impl BodyBytes {
    /// A gate letting at most `max` bytes of bodies be held at once.
    pub fn new(max: usize) -> Arc<Self> {
        Arc::new(Self {
            held: Mutex::new(0),
            max,
        })
    }

    /// Count `bytes` more if they fit (or if nothing is held); None: they do not.
    pub fn try_hold(self: &Arc<Self>, bytes: usize) -> Option<HeldBody> {
        // The lock guards a counter only; a poisoned lock cannot happen but is read through.
        let mut held = self.held.lock().unwrap_or_else(|e| e.into_inner());
        if *held != 0 && held.saturating_add(bytes) > self.max {
            return None;
        }
        *held += bytes;
        Some(HeldBody {
            gate: Arc::clone(self),
            bytes,
        })
    }

    /// Bytes held now.
    pub fn held(&self) -> usize {
        *self.held.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Drop for HeldBody {
    fn drop(&mut self) {
        let mut held = self.gate.held.lock().unwrap_or_else(|e| e.into_inner());
        *held -= self.bytes;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bodies_are_held_up_to_the_limit_and_one_always_fits() {
        let gate = BodyBytes::new(100);
        let big = gate.try_hold(150).expect("one body fits when none is held");
        assert!(gate.try_hold(1).is_none(), "over the limit");
        drop(big);
        assert_eq!(gate.held(), 0);
        let a = gate.try_hold(60).expect("fits");
        let b = gate.try_hold(40).expect("fits exactly");
        assert!(gate.try_hold(1).is_none());
        drop(a);
        let c = gate.try_hold(60).expect("room again");
        assert_eq!(gate.held(), 100);
        drop((b, c));
        assert_eq!(gate.held(), 0);
    }
}
