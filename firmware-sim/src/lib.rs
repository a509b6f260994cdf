//! The vehicle computer, emulated as a host process.
