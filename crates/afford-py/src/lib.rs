//! The PyO3 module `afford._core`.
