//! The iceoryx2 services between the vehicle computer, the vehicle simulator and the
//! host: names, the one set of service settings every side opens them with, and the
//! dead-node cleanup that lets each process survive the others' crashes.
//!
//! Services are `<prefix>auvplan/<vehicle>/{upload,nav,helm,status}`. A process that
//! was killed leaves its node and ports behind in shared memory; every process removes
//! dead nodes when it starts and then periodically, so a restarted peer finds free
//! publisher and client slots and nobody waits on a dead port.

use std::error::Error;
use std::time::Duration;

use auvplan_core::link::{HelmMsg, NavMsg, StatusMsg, UploadAck, UploadRequest};
use iceoryx2::node::NodeState;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;
use iceoryx2::service::port_factory::request_response::PortFactory as ReqResFactory;

use crate::wire::Wire;

/// The IPC flavour used everywhere: processes on one machine.
pub type Svc = ipc::Service;
pub type BoxError = Box<dyn Error + Send + Sync>;

pub type NavPublisher = Publisher<Svc, Wire<NavMsg>, ()>;
pub type NavSubscriber = Subscriber<Svc, Wire<NavMsg>, ()>;
pub type HelmPublisher = Publisher<Svc, Wire<HelmMsg>, ()>;
pub type HelmSubscriber = Subscriber<Svc, Wire<HelmMsg>, ()>;
pub type StatusPublisher = Publisher<Svc, Wire<StatusMsg>, ()>;
pub type StatusSubscriber = Subscriber<Svc, Wire<StatusMsg>, ()>;
pub type UploadFactory = ReqResFactory<Svc, [u8], Wire<UploadRequest>, Wire<UploadAck>, ()>;

/// Default vehicle name.
pub const DEFAULT_VEHICLE: &str = "auv1";

// Room for a crashed peer's ports that are not cleaned up yet, plus the host's tools
// (`run`, `upload`, `abort`, a status monitor) all attached at once.
const MAX_PUBLISHERS: usize = 4;
const MAX_SUBSCRIBERS: usize = 8;
const MAX_NODES: usize = 16;
const SUBSCRIBER_BUFFER: usize = 64;
const MAX_CLIENTS: usize = 8;
const MAX_SERVERS: usize = 2;

/// Which vehicle's services to use.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinkName {
    /// Prepended to every service name; lets test runs share a machine.
    pub prefix: String,
    pub vehicle: String,
}

impl LinkName {
    pub fn new(prefix: &str, vehicle: &str) -> Result<Self, BoxError> {
        let ok = |s: &str| {
            s.bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-' || b == b'.')
        };
        if vehicle.is_empty() || !ok(vehicle) {
            return Err(format!(
                "vehicle name {vehicle:?}: expected letters, digits, '_', '-' or '.'"
            )
            .into());
        }
        if !ok(&prefix.replace('/', "")) {
            return Err(format!("service prefix {prefix:?}: unexpected characters").into());
        }
        Ok(LinkName {
            prefix: prefix.to_string(),
            vehicle: vehicle.to_string(),
        })
    }

    pub fn service(&self, topic: &str) -> String {
        format!("{}auvplan/{}/{}", self.prefix, self.vehicle, topic)
    }

    fn service_name(&self, topic: &str) -> Result<ServiceName, BoxError> {
        let s = self.service(topic);
        ServiceName::new(&s).map_err(|e| format!("service name {s:?}: {e:?}").into())
    }
}

/// Creates this process's node and removes what dead processes left behind.
pub fn node(role: &str) -> Result<Node<Svc>, BoxError> {
    // iceoryx2 warns on stderr that it runs with its default config, which we intend.
    set_log_level(LogLevel::Error);
    let name = NodeName::new(role).map_err(|e| format!("node name {role:?}: {e:?}"))?;
    let node = NodeBuilder::new()
        .name(&name)
        .create::<Svc>()
        .map_err(|e| format!("creating the iceoryx2 node: {e:?}"))?;
    cleanup_dead_nodes(&node);
    Ok(node)
}

/// Removes the shared-memory resources of every dead node; returns how many were removed.
pub fn cleanup_dead_nodes(node: &Node<Svc>) -> usize {
    let mut dead = 0;
    // Count first: `try_cleanup_dead_nodes` reports through its own state type.
    let _ = Node::<Svc>::list(node.config(), |s| {
        if matches!(s, NodeState::Dead(_)) {
            dead += 1;
        }
        CallbackProgression::Continue
    });
    if dead > 0 {
        let _ = node.blocking_cleanup_dead_nodes(Duration::from_millis(100));
    }
    dead
}

fn pubsub<T: std::fmt::Debug + ZeroCopySend + 'static>(
    node: &Node<Svc>,
    link: &LinkName,
    topic: &str,
) -> Result<PubSubFactory<Svc, T, ()>, BoxError> {
    node.service_builder(&link.service_name(topic)?)
        .publish_subscribe::<T>()
        .max_publishers(MAX_PUBLISHERS)
        .max_subscribers(MAX_SUBSCRIBERS)
        .max_nodes(MAX_NODES)
        .subscriber_max_buffer_size(SUBSCRIBER_BUFFER)
        .history_size(1)
        .enable_safe_overflow(true)
        .open_or_create()
        .map_err(|e| format!("service {}: {e:?}", link.service(topic)).into())
}

macro_rules! endpoints {
    ($pubf:ident, $subf:ident, $t:ty, $topic:literal, $p:ty, $s:ty) => {
        pub fn $pubf(node: &Node<Svc>, link: &LinkName) -> Result<$p, BoxError> {
            pubsub::<Wire<$t>>(node, link, $topic)?
                .publisher_builder()
                .create()
                .map_err(|e| format!("{} publisher: {e:?}", link.service($topic)).into())
        }
        pub fn $subf(node: &Node<Svc>, link: &LinkName) -> Result<$s, BoxError> {
            pubsub::<Wire<$t>>(node, link, $topic)?
                .subscriber_builder()
                .create()
                .map_err(|e| format!("{} subscriber: {e:?}", link.service($topic)).into())
        }
    };
}

endpoints!(
    nav_publisher,
    nav_subscriber,
    NavMsg,
    "nav",
    NavPublisher,
    NavSubscriber
);
endpoints!(
    helm_publisher,
    helm_subscriber,
    HelmMsg,
    "helm",
    HelmPublisher,
    HelmSubscriber
);
endpoints!(
    status_publisher,
    status_subscriber,
    StatusMsg,
    "status",
    StatusPublisher,
    StatusSubscriber
);

/// The upload service (request: tables bytes with an [`UploadRequest`] header).
pub fn upload_service(node: &Node<Svc>, link: &LinkName) -> Result<UploadFactory, BoxError> {
    node.service_builder(&link.service_name("upload")?)
        .request_response::<[u8], Wire<UploadAck>>()
        .request_user_header::<Wire<UploadRequest>>()
        .max_clients(MAX_CLIENTS)
        .max_servers(MAX_SERVERS)
        .max_nodes(MAX_NODES)
        .max_active_requests_per_client(1)
        .max_response_buffer_size(2)
        .enable_safe_overflow_for_requests(true)
        .open_or_create()
        .map_err(|e| format!("service {}: {e:?}", link.service("upload")).into())
}

/// Receives every waiting message, keeping the newest valid-or-not raw value.
pub fn drain_latest<T: Copy + std::fmt::Debug + ZeroCopySend>(
    sub: &Subscriber<Svc, T, ()>,
) -> Option<T> {
    let mut last = None;
    while let Ok(Some(s)) = sub.receive() {
        last = Some(*s.payload());
    }
    last
}
