//! The vehicle computer, emulated as a host process: the auvplan core in memory
//! allocated once at start, behind the iceoryx2 link.
//!
//! [`firmware`] is the mission logic and the main loop body, [`follow`] turns a plan
//! into set-points, [`checkpoint`] is the emulated non-volatile storage, [`wire`] and
//! [`transport`] are the iceoryx2 side shared with the host tools, and [`ipc`] connects
//! the loop body to the services; [`net`] is the zenoh link to other machines;
//! [`timing`] measures each cycle's wall and CPU time.

pub mod checkpoint;
pub mod firmware;
pub mod follow;
pub mod ipc;
pub mod net;
pub mod planning;
pub mod timing;
pub mod transport;
pub mod wire;
