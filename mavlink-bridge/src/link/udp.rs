//! UDP: `udpin` listens and replies to its learned [`Peers`]; `udpout` sends to one fixed peer
//! and reads what it sends back. The kernel is asked for a large receive buffer and for its
//! count of datagrams dropped anyway (SO_RXQ_OVFL), read from the control message of every
//! `recvmsg`.

use std::net::{SocketAddr, UdpSocket};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use super::stream::Reader;
use super::{LinkOptions, Writer};
use crate::framing::FrameParser;

const MAX_PEERS: usize = 16;
/// A `udpin` peer silent for this long is forgotten (default of `timing.peer_timeout_s`).
pub const PEER_TIMEOUT: Duration = Duration::from_secs(10);

/// The peers a UDP link sends to. A `udpout` link has its one fixed peer. A `udpin` link
/// registers a sender only after a valid frame from it (signature verified when signing is
/// on: the parser emits no other), refreshes it with every valid frame and forgets it after
/// [`PEER_TIMEOUT`] of silence; when full, the one heard least recently makes room. Garbage
/// and unsigned frames therefore never register and never evict a ground station.
#[derive(Debug, Clone)]
pub struct Peers {
    fixed: bool,
    timeout: Duration,
    list: Vec<(SocketAddr, Instant)>,
}

impl Peers {
    /// The one fixed peer of `udpout`.
    pub fn fixed(addr: SocketAddr) -> Self {
        Peers {
            fixed: true,
            timeout: PEER_TIMEOUT,
            list: vec![(addr, Instant::now())],
        }
    }

    /// An empty `udpin` peer list that forgets peers silent for `timeout`.
    pub fn learned(timeout: Duration) -> Self {
        Peers {
            fixed: false,
            timeout,
            list: Vec::new(),
        }
    }

    /// A valid frame from `from` arrived at `now`.
    pub fn heard(&mut self, from: SocketAddr, now: Instant) {
        if self.fixed {
            return;
        }
        if let Some(p) = self.list.iter_mut().find(|p| p.0 == from) {
            p.1 = now;
            return;
        }
        self.expire(now);
        if self.list.len() >= MAX_PEERS {
            if let Some(i) = (0..self.list.len()).min_by_key(|&i| self.list[i].1) {
                self.list.swap_remove(i);
            }
        }
        self.list.push((from, now));
    }

    /// Forgets the peers silent for longer than the timeout.
    pub fn expire(&mut self, now: Instant) {
        if !self.fixed {
            let t = self.timeout;
            self.list
                .retain(|p| now.saturating_duration_since(p.1) <= t);
        }
    }

    /// The peers to send to at `now`.
    pub fn live(&mut self, now: Instant) -> impl Iterator<Item = &SocketAddr> {
        self.expire(now);
        self.list.iter().map(|p| &p.0)
    }

    /// Number of peers.
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// No peer.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }
}

/// Sets an integer socket option; errors are ignored (the option is an optimisation or a
/// counter, the link works without it).
fn set_int_option(sock: &UdpSocket, name: libc::c_int, value: libc::c_int) {
    use std::os::fd::AsRawFd;
    // SAFETY: a valid socket fd (borrowed for the call) and a pointer to a live c_int whose
    // size is passed as the option length.
    unsafe {
        libc::setsockopt(
            sock.as_raw_fd(),
            libc::SOL_SOCKET,
            name,
            &value as *const libc::c_int as *const libc::c_void,
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        );
    }
}

/// Asks the kernel for a 4 MB receive buffer (capped by net.core.rmem_max): a burst of
/// datagrams while the process is descheduled then waits instead of being dropped. And asks
/// it to report how many datagrams it dropped anyway (SO_RXQ_OVFL).
fn prepare_udp(sock: &UdpSocket) {
    set_int_option(sock, libc::SO_RCVBUF, 4 << 20);
    set_int_option(sock, libc::SO_RXQ_OVFL, 1);
}

/// One datagram: its length, sender and the kernel's cumulative drop count for the socket
/// (the SO_RXQ_OVFL control message; absent until the first drop).
fn recv_counting_drops(
    sock: &UdpSocket,
    buf: &mut [u8],
) -> std::io::Result<(usize, SocketAddr, Option<u32>)> {
    use std::os::fd::AsRawFd;
    // SAFETY: sockaddr_storage and msghdr are plain C structs for which all-zero is valid.
    let mut addr: libc::sockaddr_storage = unsafe { std::mem::zeroed() };
    let mut iov = libc::iovec {
        iov_base: buf.as_mut_ptr() as *mut libc::c_void,
        iov_len: buf.len(),
    };
    // Room for one u32 control message, aligned for cmsghdr.
    let mut control = [0u64; 8];
    // SAFETY: as above.
    let mut msg: libc::msghdr = unsafe { std::mem::zeroed() };
    msg.msg_name = &mut addr as *mut libc::sockaddr_storage as *mut libc::c_void;
    msg.msg_namelen = std::mem::size_of::<libc::sockaddr_storage>() as libc::socklen_t;
    msg.msg_iov = &mut iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control.as_mut_ptr() as *mut libc::c_void;
    msg.msg_controllen = std::mem::size_of_val(&control) as _;
    // SAFETY: every pointer in `msg` points to a live local buffer of the length given with
    // it, and the fd is valid for the duration of the call.
    let n = unsafe { libc::recvmsg(sock.as_raw_fd(), &mut msg, 0) };
    if n < 0 {
        return Err(std::io::Error::last_os_error());
    }
    let mut drops = None;
    // SAFETY: the CMSG_* macros walk the control buffer the kernel has just filled, within
    // msg_controllen; the data of an SO_RXQ_OVFL message is one u32 (read unaligned).
    unsafe {
        let mut c = libc::CMSG_FIRSTHDR(&msg);
        while !c.is_null() {
            if (*c).cmsg_level == libc::SOL_SOCKET && (*c).cmsg_type == libc::SO_RXQ_OVFL {
                drops = Some(std::ptr::read_unaligned(libc::CMSG_DATA(c) as *const u32));
            }
            c = libc::CMSG_NXTHDR(&msg, c);
        }
    }
    let from = sockaddr_to_std(&addr).ok_or_else(|| {
        std::io::Error::new(std::io::ErrorKind::InvalidData, "unknown address family")
    })?;
    Ok((n as usize, from, drops))
}

fn sockaddr_to_std(a: &libc::sockaddr_storage) -> Option<SocketAddr> {
    match a.ss_family as libc::c_int {
        libc::AF_INET => {
            // SAFETY: the family says the storage holds a sockaddr_in, which it is large and
            // aligned enough for.
            let v4 = unsafe { &*(a as *const libc::sockaddr_storage as *const libc::sockaddr_in) };
            Some(SocketAddr::from((
                u32::from_be(v4.sin_addr.s_addr).to_be_bytes(),
                u16::from_be(v4.sin_port),
            )))
        }
        libc::AF_INET6 => {
            // SAFETY: as above, for sockaddr_in6.
            let v6 = unsafe { &*(a as *const libc::sockaddr_storage as *const libc::sockaddr_in6) };
            Some(SocketAddr::from((
                v6.sin6_addr.s6_addr,
                u16::from_be(v6.sin6_port),
            )))
        }
        _ => None,
    }
}

/// Opens `udpin:ADDR` (`listen`) or `udpout:ADDR` and starts its reader.
pub(super) fn open(
    addr: &SocketAddr,
    listen: bool,
    output: bool,
    reader: Reader,
    opts: &LinkOptions,
) -> std::io::Result<Writer> {
    let sock = if listen {
        UdpSocket::bind(addr)?
    } else {
        let any: SocketAddr = if addr.is_ipv4() {
            SocketAddr::from(([0u8; 4], 0))
        } else {
            SocketAddr::from(([0u16; 8], 0))
        };
        UdpSocket::bind(any)?
    };
    prepare_udp(&sock);
    let peers = Arc::new(Mutex::new(if listen {
        Peers::learned(opts.peer_timeout)
    } else {
        Peers::fixed(*addr)
    }));
    let rsock = sock.try_clone()?;
    let p2 = peers.clone();
    thread::Builder::new()
        .name(format!("udp-rx-{}", reader.index))
        .spawn(move || {
            let mut parser = FrameParser::new();
            let mut buf = [0u8; 65536];
            loop {
                match recv_counting_drops(&rsock, &mut buf) {
                    Ok((n, from, drops)) => {
                        if let Some(d) = drops {
                            parser.counters.kernel_drops = d as u64;
                        }
                        let before = parser.counters.frames_ok;
                        if !reader.parse(&mut parser, &buf[..n], true) {
                            return;
                        }
                        // Only a sender of a valid (verified) frame is a peer.
                        if parser.counters.frames_ok > before {
                            if let Ok(mut p) = p2.lock() {
                                p.heard(from, Instant::now());
                            }
                        }
                    }
                    // ICMP port unreachable from an absent udpout peer: ignore.
                    Err(_) => thread::sleep(Duration::from_millis(1)),
                }
            }
        })?;
    Ok(if output {
        Writer::Udp { sock, peers }
    } else {
        Writer::None
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::LinkSpec;
    use crate::link::{Event, Link};
    use std::sync::mpsc::sync_channel;

    fn a(port: u16) -> SocketAddr {
        SocketAddr::from(([127, 0, 0, 1], port))
    }

    #[test]
    fn peers_are_refreshed_expire_after_silence_and_the_quietest_makes_room() {
        let t0 = Instant::now();
        let mut p = Peers::learned(Duration::from_secs(10));
        p.heard(a(14550), t0);
        for k in 0..MAX_PEERS as u16 {
            p.heard(a(20000 + k), t0 + Duration::from_millis(10 + k as u64));
            // The ground station keeps talking.
            p.heard(a(14550), t0 + Duration::from_millis(20 + k as u64));
        }
        let live: Vec<_> = p.live(t0 + Duration::from_secs(1)).copied().collect();
        assert_eq!(live.len(), MAX_PEERS);
        assert!(live.contains(&a(14550)));
        // The first newcomer (heard least recently) made room; the others are there.
        assert!(!live.contains(&a(20000)));
        // Silence: everyone is forgotten after the timeout.
        assert_eq!(p.live(t0 + Duration::from_secs(11)).count(), 0);
        // A fixed udpout peer never expires.
        let mut f = Peers::fixed(a(1));
        f.heard(a(2), t0);
        assert_eq!(
            f.live(t0 + Duration::from_secs(3600))
                .copied()
                .collect::<Vec<_>>(),
            vec![a(1)]
        );
    }

    #[test]
    fn garbage_datagrams_register_no_peer_and_kernel_drops_are_read() {
        let (tx, rx) = sync_channel(64);
        // A free port: bind one, read it back, release it.
        let port = UdpSocket::bind(a(0)).unwrap().local_addr().unwrap().port();
        let spec = LinkSpec::UdpIn(a(port));
        let link = Link::open(spec, true, true, 0, tx, &LinkOptions::default()).unwrap();
        let gcs = UdpSocket::bind(a(0)).unwrap();
        let mut frame = [0u8; crate::framing::MAX_FRAME];
        let hb = crate::dialect::MavMessage::HEARTBEAT(crate::dialect::HEARTBEAT_DATA::default());
        let h = mavlink_core::MavHeader {
            system_id: 255,
            component_id: 190,
            sequence: 0,
        };
        let n = crate::framing::encode_v2(h, &hb, None, &mut frame);
        gcs.send_to(&frame[..n], a(port)).unwrap();
        let junk: Vec<UdpSocket> = (0..16).map(|_| UdpSocket::bind(a(0)).unwrap()).collect();
        for j in &junk {
            j.send_to(&[0xFD], a(port)).unwrap();
        }
        // The frame reached the core; wait until the 16 junk datagrams were parsed too.
        let ev = rx.recv_timeout(Duration::from_secs(5)).unwrap();
        assert!(matches!(ev, Event::Frame { .. }));
        let deadline = Instant::now() + Duration::from_secs(5);
        while link.counters().truncated < 16 && Instant::now() < deadline {
            thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(link.counters().truncated, 16);
        assert_eq!(link.peers(), vec![gcs.local_addr().unwrap()]);
        assert_eq!(link.counters().kernel_drops, 0);
    }
}
