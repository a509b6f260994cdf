//! The firmware's [`Io`] over the iceoryx2 services.

use std::time::Instant;

use auvplan_core::link::{HelmMsg, NavMsg, StatusMsg, UploadAck, UploadRequest};
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;

use crate::firmware::Io;
use crate::transport::{
    self, BoxError, HelmPublisher, LinkName, NavSubscriber, StatusPublisher, Svc,
};
use crate::wire::Wire;

type UploadServer = Server<Svc, [u8], Wire<UploadRequest>, Wire<UploadAck>, ()>;

/// The vehicle computer's ports.
#[derive(Debug)]
pub struct FirmwareIo {
    nav: NavSubscriber,
    helm: HelmPublisher,
    status: StatusPublisher,
    upload: UploadServer,
    start: Instant,
    /// Something arrived in the last poll: the loop should not sleep.
    pub busy: bool,
    /// Helm set-points sent so far.
    pub helms_sent: u64,
}

impl FirmwareIo {
    pub fn new(node: &Node<Svc>, link: &LinkName) -> Result<Self, BoxError> {
        let upload = transport::upload_service(node, link)?
            .server_builder()
            .create()
            .map_err(|e| format!("{} server: {e:?}", link.service("upload")))?;
        Ok(FirmwareIo {
            nav: transport::nav_subscriber(node, link)?,
            helm: transport::helm_publisher(node, link)?,
            status: transport::status_publisher(node, link)?,
            upload,
            start: Instant::now(),
            busy: false,
            helms_sent: 0,
        })
    }
}

impl Io for FirmwareIo {
    fn wall_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    fn recv_nav(&mut self) -> Option<NavMsg> {
        match self.nav.receive() {
            Ok(Some(s)) => {
                self.busy = true;
                Some(s.payload().0)
            }
            _ => None,
        }
    }

    fn serve_request(&mut self, f: &mut dyn FnMut(&UploadRequest, &[u8]) -> UploadAck) {
        if let Ok(Some(req)) = self.upload.receive() {
            self.busy = true;
            let ack = f(&req.user_header().0, req.payload());
            // A client that died before the answer is no error of ours.
            let _ = req.send_copy(Wire(ack));
        }
    }

    fn send_helm(&mut self, m: &HelmMsg) {
        self.helms_sent += 1;
        let _ = self.helm.send_copy(Wire(*m));
    }

    fn send_status(&mut self, m: &StatusMsg) {
        let _ = self.status.send_copy(Wire(*m));
    }
}
