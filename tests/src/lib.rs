//! Shared helpers for auvplan's cross-crate tests.
