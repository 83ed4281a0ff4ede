//! [`MotorMask`]: a set of motor indices, used by [`crate::LimitReport`] without allocating.

use serde::{Deserialize, Serialize};

/// Most motors one call of [`crate::MotorModel::apply`] handles (the bits of a [`MotorMask`]).
pub const MAX_MOTORS: usize = 64;

/// A set of motor indices `0..MAX_MOTORS` stored as bits (bit i = motor i).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct MotorMask(pub u64);

impl MotorMask {
    /// The empty set.
    pub const EMPTY: MotorMask = MotorMask(0);

    /// Whether motor `index` is in the set (`false` for indices `>= MAX_MOTORS`).
    pub fn contains(self, index: usize) -> bool {
        index < MAX_MOTORS && self.0 & (1 << index) != 0
    }

    /// Adds motor `index`; indices `>= MAX_MOTORS` are ignored.
    pub fn insert(&mut self, index: usize) {
        if index < MAX_MOTORS {
            self.0 |= 1 << index;
        }
    }

    /// Number of motors in the set.
    pub fn count(self) -> usize {
        self.0.count_ones() as usize
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The motor indices in increasing order.
    pub fn iter(self) -> impl Iterator<Item = usize> {
        (0..MAX_MOTORS).filter(move |&i| self.contains(i))
    }
}
