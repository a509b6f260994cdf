//! The core's link messages as iceoryx2 payloads.
//!
//! iceoryx2 moves a payload by sharing its bytes, so it requires the unsafe marker
//! `ZeroCopySend`. The core forbids unsafe code, so the marker is put on a transparent
//! newtype here, and only for the core's link messages.
#![allow(unsafe_code)]

use auvplan_core::link::{HelmMsg, NavMsg, StatusMsg, UploadAck, UploadRequest};
use iceoryx2::prelude::ZeroCopySend;

/// A core link message as it travels through shared memory.
#[repr(transparent)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wire<T>(pub T);

macro_rules! zero_copy {
    ($t:ty, $name:literal) => {
        // SAFETY: `Wire<$t>` is `repr(transparent)` over a `repr(C)` struct of integers,
        // floats and integer arrays only: plain old data with no pointers, references,
        // `bool`s or enums, no implicit padding (size asserted in auvplan_core::link), and
        // so identical in every process and valid for every bit pattern. Receivers still
        // validate it before use.
        unsafe impl ZeroCopySend for Wire<$t> {
            unsafe fn type_name() -> &'static str {
                $name
            }
        }
    };
}

zero_copy!(NavMsg, "auvplan.NavMsg.v1");
zero_copy!(HelmMsg, "auvplan.HelmMsg.v1");
zero_copy!(StatusMsg, "auvplan.StatusMsg.v1");
zero_copy!(UploadRequest, "auvplan.UploadRequest.v1");
zero_copy!(UploadAck, "auvplan.UploadAck.v1");
