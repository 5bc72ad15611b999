//! Shared helpers for the HIL tests.
