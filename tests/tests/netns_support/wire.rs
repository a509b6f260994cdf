//! netem in user space: a relay that carries Ethernet frames between two interfaces of
//! the test's middle ("wire") namespace, dropping and delaying them as `tc qdisc ...
//! netem loss P delay D J` would, per frame and per direction, independently (so, as
//! netem with jitter does, it may reorder).
//!
//! It exists because kernels built without `CONFIG_NET_SCH_NETEM` (this project's CI
//! machines among them) have no netem: the test uses the kernel's netem where there is
//! one and this relay otherwise. It sees only the frames of the two veth ends it is
//! bound to, in a namespace of the test's own.
//!
//! Raw `AF_PACKET` sockets need `libc` and `unsafe`; the relay is test code only.
#![allow(unsafe_code)]

use std::collections::BinaryHeap;
use std::ffi::CString;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// What the wire does to each frame, per direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impairment {
    /// Probability a frame is dropped, 0..=1 (1: the link is cut).
    pub loss: f64,
    pub delay: Duration,
    /// Each frame's delay is uniform in `delay ± jitter`.
    pub jitter: Duration,
}

impl Impairment {
    pub const NONE: Impairment = Impairment {
        loss: 0.0,
        delay: Duration::ZERO,
        jitter: Duration::ZERO,
    };
    pub const CUT: Impairment = Impairment {
        loss: 1.0,
        ..Impairment::NONE
    };
}

/// Frame counts of a relay, both directions together.
#[derive(Debug, Default)]
pub struct Counts {
    pub forwarded: AtomicU64,
    pub dropped: AtomicU64,
    /// Frames the far side refused (too long: an offloaded super-frame).
    pub send_errors: AtomicU64,
}

/// The running relay; stopped (threads joined) on drop.
#[derive(Debug)]
pub struct Wire {
    settings: Arc<Mutex<Impairment>>,
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
    pub counts: Arc<Counts>,
}

fn os_err(what: &str) -> String {
    format!("{what}: {}", std::io::Error::last_os_error())
}

/// Moves the calling thread into the named network namespace (`ip netns add NAME`).
fn enter_netns(name: &str) -> Result<(), String> {
    let f = std::fs::File::open(format!("/run/netns/{name}"))
        .map_err(|e| format!("/run/netns/{name}: {e}"))?;
    // SAFETY: setns on a valid namespace fd affects only this thread.
    let r = unsafe { libc::setns(f.as_raw_fd(), libc::CLONE_NEWNET) };
    if r != 0 {
        return Err(os_err("setns"));
    }
    Ok(())
}

/// A raw socket bound to one interface, every protocol.
fn packet_socket(ifname: &str) -> Result<OwnedFd, String> {
    let proto = (libc::ETH_P_ALL as u16).to_be();
    // SAFETY: plain socket(2); the fd is owned below.
    let fd = unsafe { libc::socket(libc::AF_PACKET, libc::SOCK_RAW, i32::from(proto)) };
    if fd < 0 {
        return Err(os_err("socket(AF_PACKET)"));
    }
    // SAFETY: fd is a fresh, valid descriptor nobody else owns.
    let fd = unsafe { OwnedFd::from_raw_fd(fd) };
    let name = CString::new(ifname).map_err(|e| e.to_string())?;
    // SAFETY: a NUL-terminated name.
    let index = unsafe { libc::if_nametoindex(name.as_ptr()) };
    if index == 0 {
        return Err(os_err(&format!("if_nametoindex({ifname})")));
    }
    // SAFETY: sockaddr_ll is plain data; all-zero is a valid value.
    let mut sll: libc::sockaddr_ll = unsafe { std::mem::zeroed() };
    sll.sll_family = libc::AF_PACKET as u16;
    sll.sll_protocol = proto;
    sll.sll_ifindex = index as i32;
    // SAFETY: a valid sockaddr_ll and its size.
    let r = unsafe {
        libc::bind(
            fd.as_raw_fd(),
            (&raw const sll).cast(),
            std::mem::size_of::<libc::sockaddr_ll>() as libc::socklen_t,
        )
    };
    if r != 0 {
        return Err(os_err(&format!("bind({ifname})")));
    }
    Ok(fd)
}

/// One frame received on `fd` that the interface received (not one it sent), or
/// `None` when none is waiting.
fn recv(fd: &OwnedFd, buf: &mut [u8]) -> Option<usize> {
    loop {
        // SAFETY: as above.
        let mut sll: libc::sockaddr_ll = unsafe { std::mem::zeroed() };
        let mut len = std::mem::size_of::<libc::sockaddr_ll>() as libc::socklen_t;
        // SAFETY: buf and sll are valid for the lengths given.
        let n = unsafe {
            libc::recvfrom(
                fd.as_raw_fd(),
                buf.as_mut_ptr().cast(),
                buf.len(),
                libc::MSG_DONTWAIT,
                (&raw mut sll).cast(),
                &mut len,
            )
        };
        if n < 0 {
            return None;
        }
        if sll.sll_pkttype == libc::PACKET_OUTGOING {
            continue; // our own frame, sent out of this interface
        }
        return Some(n as usize);
    }
}

fn send(fd: &OwnedFd, frame: &[u8]) -> bool {
    // SAFETY: frame is valid for its length; the socket is bound to its interface.
    let n = unsafe { libc::send(fd.as_raw_fd(), frame.as_ptr().cast(), frame.len(), 0) };
    n == frame.len() as isize
}

fn wait_readable(fd: &OwnedFd, timeout: Duration) {
    let mut p = libc::pollfd {
        fd: fd.as_raw_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    let ms = timeout.as_millis().clamp(0, 20) as i32;
    // SAFETY: one valid pollfd.
    unsafe { libc::poll(&mut p, 1, ms) };
}

fn sum16(data: &[u8], mut acc: u32) -> u32 {
    let mut chunks = data.chunks_exact(2);
    for c in &mut chunks {
        acc += u32::from(u16::from_be_bytes([c[0], c[1]]));
    }
    if let [last] = chunks.remainder() {
        acc += u32::from(*last) << 8;
    }
    acc
}

fn fold(mut acc: u32) -> u16 {
    while acc > 0xffff {
        acc = (acc & 0xffff) + (acc >> 16);
    }
    !(acc as u16)
}

/// Fills in the TCP or UDP checksum of an IPv4 frame. A veth sender leaves it to
/// "hardware" (checksum offload); the frame re-sent from a raw socket must carry it.
fn fix_checksum(frame: &mut [u8]) {
    if frame.len() < 34 || frame[12..14] != [0x08, 0x00] {
        return;
    }
    let ip = &frame[14..];
    let ihl = usize::from(ip[0] & 0x0f) * 4;
    let total = usize::from(u16::from_be_bytes([ip[2], ip[3]]));
    let fragmented = u16::from_be_bytes([ip[6], ip[7]]) & 0x3fff != 0;
    let proto = ip[9];
    if ihl < 20 || total < ihl || 14 + total > frame.len() || fragmented {
        return;
    }
    let at = match proto {
        6 => 16,
        17 => 6,
        _ => return,
    };
    let l4_len = total - ihl;
    if l4_len < at + 2 {
        return;
    }
    let mut pseudo = [0u8; 12];
    pseudo[..8].copy_from_slice(&frame[26..34]);
    pseudo[9] = proto;
    pseudo[10..].copy_from_slice(&(l4_len as u16).to_be_bytes());
    let l4 = 14 + ihl;
    frame[l4 + at] = 0;
    frame[l4 + at + 1] = 0;
    let mut c = fold(sum16(&frame[l4..l4 + l4_len], sum16(&pseudo, 0)));
    if proto == 17 && c == 0 {
        c = 0xffff;
    }
    frame[l4 + at..l4 + at + 2].copy_from_slice(&c.to_be_bytes());
}

/// A frame waiting for its time on the wire (earliest first).
struct Queued {
    due: Instant,
    seq: u64,
    frame: Vec<u8>,
}

impl PartialEq for Queued {
    fn eq(&self, o: &Self) -> bool {
        (self.due, self.seq) == (o.due, o.seq)
    }
}
impl Eq for Queued {}
impl PartialOrd for Queued {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Queued {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        (o.due, o.seq).cmp(&(self.due, self.seq))
    }
}

struct Rng(u64);

impl Rng {
    /// Uniform in [0, 1).
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn direction(
    from: Arc<OwnedFd>,
    to: Arc<OwnedFd>,
    settings: Arc<Mutex<Impairment>>,
    stop: Arc<AtomicBool>,
    counts: Arc<Counts>,
    seed: u64,
) {
    let mut rng = Rng(seed | 1);
    let mut queue = BinaryHeap::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut seq = 0u64;
    while !stop.load(Ordering::Relaxed) {
        let now = Instant::now();
        while queue.peek().is_some_and(|q: &Queued| q.due <= now) {
            if let Some(q) = queue.pop() {
                if send(&to, &q.frame) {
                    counts.forwarded.fetch_add(1, Ordering::Relaxed);
                } else {
                    counts.send_errors.fetch_add(1, Ordering::Relaxed);
                }
            }
        }
        let idle = queue.peek().map_or(Duration::from_millis(20), |q| {
            q.due.saturating_duration_since(now)
        });
        wait_readable(&from, idle);
        let imp = *settings.lock().unwrap_or_else(|e| e.into_inner());
        while let Some(n) = recv(&from, &mut buf) {
            if imp.loss > 0.0 && rng.next() < imp.loss {
                counts.dropped.fetch_add(1, Ordering::Relaxed);
                continue;
            }
            let mut frame = buf[..n].to_vec();
            fix_checksum(&mut frame);
            let j = imp.jitter.as_secs_f64() * (2.0 * rng.next() - 1.0);
            let d = (imp.delay.as_secs_f64() + j).max(0.0);
            seq += 1;
            queue.push(Queued {
                due: Instant::now() + Duration::from_secs_f64(d),
                seq,
                frame,
            });
        }
    }
}

impl Wire {
    /// Starts relaying between interfaces `a` and `b` of namespace `ns`.
    pub fn start(ns: &str, a: &str, b: &str) -> Result<Wire, String> {
        let (ns, a, b) = (ns.to_string(), a.to_string(), b.to_string());
        // The sockets are made in the namespace, by a thread that only does that.
        let (fa, fb) = std::thread::spawn(move || -> Result<(OwnedFd, OwnedFd), String> {
            enter_netns(&ns)?;
            Ok((packet_socket(&a)?, packet_socket(&b)?))
        })
        .join()
        .map_err(|_| "the namespace thread panicked".to_string())??;
        let (fa, fb) = (Arc::new(fa), Arc::new(fb));
        let settings = Arc::new(Mutex::new(Impairment::NONE));
        let stop = Arc::new(AtomicBool::new(false));
        let counts = Arc::new(Counts::default());
        let threads = [(fa.clone(), fb.clone(), 0x9e37), (fb, fa, 0x7f4a)]
            .into_iter()
            .map(|(from, to, seed)| {
                let (s, st, c) = (settings.clone(), stop.clone(), counts.clone());
                std::thread::spawn(move || direction(from, to, s, st, c, seed))
            })
            .collect();
        Ok(Wire {
            settings,
            stop,
            threads,
            counts,
        })
    }

    pub fn set(&self, i: Impairment) {
        *self.settings.lock().unwrap_or_else(|e| e.into_inner()) = i;
    }

    pub fn counts(&self) -> (u64, u64, u64) {
        (
            self.counts.forwarded.load(Ordering::Relaxed),
            self.counts.dropped.load(Ordering::Relaxed),
            self.counts.send_errors.load(Ordering::Relaxed),
        )
    }
}

impl Drop for Wire {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_of_a_known_udp_frame() {
        // IPv4 UDP 10.0.0.1:1 -> 10.0.0.2:2, payload "hi"; checksum by hand: 0x..
        let mut f = vec![0u8; 14];
        f[12] = 0x08;
        let ip = [
            0x45, 0, 0, 30, 0, 0, 0x40, 0, 64, 17, 0, 0, 10, 0, 0, 1, 10, 0, 0, 2,
        ];
        f.extend(ip);
        f.extend([0, 1, 0, 2, 0, 10, 0, 0, b'h', b'i']);
        fix_checksum(&mut f);
        // Verifying: the sum over pseudo-header and datagram, checksum included, is 0xffff.
        let l4 = &f[34..];
        let mut pseudo = [0u8; 12];
        pseudo[..8].copy_from_slice(&f[26..34]);
        pseudo[9] = 17;
        pseudo[11] = 10;
        assert_eq!(fold(sum16(l4, sum16(&pseudo, 0))), 0);
    }
}
