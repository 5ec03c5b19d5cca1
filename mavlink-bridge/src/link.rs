//! Transports: `udpin`, `udpout`, `tcpin`, `tcpout`, `serial`, `stdin`, `stdout`, any number.
//!
//! Every link has a reader thread that turns bytes into [`Frame`]s (its own
//! [`FrameParser`], so one link's garbage cannot disturb another's frames) and sends them to
//! the core over one channel. Sending never blocks the core: UDP is sent directly (a peer
//! that is not there yet costs one failed send, counted); TCP, serial and stdout go through a
//! bounded queue to a writer thread (a full queue drops the frame, counted). `tcpout` and
//! `serial` reconnect with exponential back-off (0.1 s doubling to 5 s); `tcpin` serves any
//! number of clients and forgets the ones that leave; `udpin` replies to every peer that has
//! written to it, not only the latest.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use mavlink_core::SigningData;

use crate::config::LinkSpec;
use crate::framing::{Frame, FrameParser, LinkCounters};

/// What reader threads tell the core.
#[derive(Debug)]
pub enum Event {
    /// A valid frame on link `link`, with its arrival time.
    Frame {
        /// Link index.
        link: usize,
        /// The frame.
        frame: Box<Frame>,
        /// When its last byte was read.
        arrival: Instant,
    },
    /// A link's state changed (connected, disconnected, error), for the log.
    Status {
        /// Link index.
        link: usize,
        /// What happened.
        text: String,
    },
    /// A stream input ended (stdin closed).
    Eof {
        /// Link index.
        link: usize,
    },
}

/// Per-link shared counters.
pub type SharedCounters = Arc<Mutex<LinkCounters>>;

enum Writer {
    /// UDP: send to these peers.
    Udp {
        sock: UdpSocket,
        peers: Arc<Mutex<Peers>>,
    },
    /// A writer thread behind a bounded queue.
    Queue(SyncSender<Vec<u8>>),
    /// Input-only link.
    None,
}

/// One open link.
pub struct Link {
    /// What was asked for.
    pub spec: LinkSpec,
    /// Sensor data is accepted from it.
    pub input: bool,
    /// Estimates are published on it.
    pub output: bool,
    /// Its parser's counters.
    pub counters: SharedCounters,
    writer: Writer,
}

/// What every link of a bridge shares.
#[derive(Clone)]
pub struct LinkOptions {
    /// Verify incoming and sign outgoing frames with this key.
    pub signing: Option<Arc<SigningData>>,
    /// A `udpin` peer silent for this long is forgotten.
    pub peer_timeout: Duration,
}

impl Default for LinkOptions {
    fn default() -> Self {
        LinkOptions {
            signing: None,
            peer_timeout: PEER_TIMEOUT,
        }
    }
}

/// Why a link could not be opened.
#[derive(Debug, thiserror::Error)]
#[error("link {spec}: {source}")]
pub struct LinkError {
    /// The link.
    pub spec: String,
    /// The OS error.
    pub source: std::io::Error,
}

const QUEUE: usize = 256;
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

fn backoff(d: &mut Duration) {
    thread::sleep(*d);
    *d = (*d * 2).min(Duration::from_secs(5));
}

fn parse_into(
    parser: &mut FrameParser,
    data: &[u8],
    datagram: bool,
    signing: Option<&SigningData>,
    link: usize,
    tx: &SyncSender<Event>,
    counters: &SharedCounters,
) -> bool {
    let arrival = Instant::now();
    let mut alive = true;
    let mut emit = |f: Frame| {
        if tx
            .send(Event::Frame {
                link,
                frame: Box::new(f),
                arrival,
            })
            .is_err()
        {
            alive = false;
        }
    };
    if datagram {
        parser.push_datagram(data, signing, &mut emit);
    } else {
        parser.push(data, signing, &mut emit);
    }
    if let Ok(mut c) = counters.lock() {
        *c = parser.counters;
    }
    alive
}

/// Reads a byte stream until it ends or fails; returns false when the core has gone.
fn read_stream<R: Read>(
    r: &mut R,
    signing: Option<&SigningData>,
    link: usize,
    tx: &SyncSender<Event>,
    counters: &SharedCounters,
    parser: &mut FrameParser,
) -> std::io::Result<bool> {
    let mut buf = [0u8; 4096];
    loop {
        match r.read(&mut buf) {
            Ok(0) => return Ok(true),
            Ok(n) => {
                if !parse_into(parser, &buf[..n], false, signing, link, tx, counters) {
                    return Ok(false);
                }
            }
            Err(e) if matches!(e.kind(), std::io::ErrorKind::Interrupted) => {}
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(e) => return Err(e),
        }
    }
}

fn spawn_writer<F>(name: String, mut write: F) -> SyncSender<Vec<u8>>
where
    F: FnMut(&[u8]) + Send + 'static,
{
    let (tx, rx): (SyncSender<Vec<u8>>, Receiver<Vec<u8>>) = sync_channel(QUEUE);
    thread::Builder::new()
        .name(name)
        .spawn(move || {
            for buf in rx {
                write(&buf);
            }
        })
        .expect("spawn writer thread");
    tx
}

impl Link {
    /// Opens a link and starts its threads.
    pub fn open(
        spec: LinkSpec,
        input: bool,
        output: bool,
        index: usize,
        events: SyncSender<Event>,
        opts: &LinkOptions,
    ) -> Result<Link, LinkError> {
        let signing = opts.signing.clone();
        let err = |source| LinkError {
            spec: spec.to_string(),
            source,
        };
        let counters: SharedCounters = Arc::default();
        let writer = match &spec {
            LinkSpec::UdpIn(addr) | LinkSpec::UdpOut(addr) => {
                let is_in = matches!(spec, LinkSpec::UdpIn(_));
                let sock = if is_in {
                    UdpSocket::bind(addr).map_err(err)?
                } else {
                    let any: SocketAddr = if addr.is_ipv4() {
                        "0.0.0.0:0".parse().expect("literal")
                    } else {
                        "[::]:0".parse().expect("literal")
                    };
                    UdpSocket::bind(any).map_err(err)?
                };
                prepare_udp(&sock);
                let peers = Arc::new(Mutex::new(if is_in {
                    Peers::learned(opts.peer_timeout)
                } else {
                    Peers::fixed(*addr)
                }));
                let rsock = sock.try_clone().map_err(err)?;
                let (p2, c2, s2, tx) = (
                    peers.clone(),
                    counters.clone(),
                    signing.clone(),
                    events.clone(),
                );
                thread::Builder::new()
                    .name(format!("udp-rx-{index}"))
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
                                    if !parse_into(
                                        &mut parser,
                                        &buf[..n],
                                        true,
                                        s2.as_deref(),
                                        index,
                                        &tx,
                                        &c2,
                                    ) {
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
                    })
                    .map_err(err)?;
                if output {
                    Writer::Udp { sock, peers }
                } else {
                    Writer::None
                }
            }
            LinkSpec::TcpIn(addr) => {
                let listener = TcpListener::bind(addr).map_err(err)?;
                let clients: Arc<Mutex<Vec<TcpStream>>> = Arc::default();
                let (cl, c2, s2, tx) = (
                    clients.clone(),
                    counters.clone(),
                    signing.clone(),
                    events.clone(),
                );
                thread::Builder::new()
                    .name(format!("tcp-accept-{index}"))
                    .spawn(move || {
                        for stream in listener.incoming().flatten() {
                            let peer = stream
                                .peer_addr()
                                .map(|a| a.to_string())
                                .unwrap_or_default();
                            let _ = stream.set_nodelay(true);
                            let _ = stream.set_write_timeout(Some(Duration::from_millis(200)));
                            if let Ok(w) = stream.try_clone() {
                                if let Ok(mut c) = cl.lock() {
                                    c.push(w);
                                }
                            }
                            let _ = tx.send(Event::Status {
                                link: index,
                                text: format!("client {peer} connected"),
                            });
                            let (c3, s3, tx3) = (c2.clone(), s2.clone(), tx.clone());
                            let mut rs = stream;
                            let _ = thread::Builder::new()
                                .name(format!("tcp-rx-{index}"))
                                .spawn(move || {
                                    // Each client has its own parser: streams never mix.
                                    let mut parser = FrameParser::new();
                                    let r = read_stream(
                                        &mut rs,
                                        s3.as_deref(),
                                        index,
                                        &tx3,
                                        &c3,
                                        &mut parser,
                                    );
                                    let _ = tx3.send(Event::Status {
                                        link: index,
                                        text: format!(
                                            "client {peer} left ({})",
                                            match r {
                                                Ok(_) => "closed".to_string(),
                                                Err(e) => e.to_string(),
                                            }
                                        ),
                                    });
                                });
                        }
                    })
                    .map_err(err)?;
                if output {
                    Writer::Queue(spawn_writer(format!("tcp-tx-{index}"), move |buf| {
                        if let Ok(mut c) = clients.lock() {
                            c.retain_mut(|s| s.write_all(buf).is_ok());
                        }
                    }))
                } else {
                    Writer::None
                }
            }
            LinkSpec::TcpOut(addr) => {
                let addr = *addr;
                let current: Arc<Mutex<Option<TcpStream>>> = Arc::default();
                let (cur, c2, s2, tx) = (
                    current.clone(),
                    counters.clone(),
                    signing.clone(),
                    events.clone(),
                );
                thread::Builder::new()
                    .name(format!("tcp-connect-{index}"))
                    .spawn(move || {
                        let mut parser = FrameParser::new();
                        let mut delay = Duration::from_millis(100);
                        loop {
                            match TcpStream::connect_timeout(&addr, Duration::from_secs(2)) {
                                Ok(mut s) => {
                                    delay = Duration::from_millis(100);
                                    let _ = s.set_nodelay(true);
                                    let _ = s.set_write_timeout(Some(Duration::from_millis(200)));
                                    if let (Ok(w), Ok(mut c)) = (s.try_clone(), cur.lock()) {
                                        *c = Some(w);
                                    }
                                    let _ = tx.send(Event::Status {
                                        link: index,
                                        text: format!("connected to {addr}"),
                                    });
                                    let r = read_stream(
                                        &mut s,
                                        s2.as_deref(),
                                        index,
                                        &tx,
                                        &c2,
                                        &mut parser,
                                    );
                                    if let Ok(mut c) = cur.lock() {
                                        *c = None;
                                    }
                                    if matches!(r, Ok(false)) {
                                        return;
                                    }
                                    let _ = tx.send(Event::Status {
                                        link: index,
                                        text: format!("{addr} went away; reconnecting"),
                                    });
                                    parser.reset();
                                }
                                Err(_) => backoff(&mut delay),
                            }
                        }
                    })
                    .map_err(err)?;
                if output {
                    Writer::Queue(spawn_writer(format!("tcp-tx-{index}"), move |buf| {
                        if let Ok(mut c) = current.lock() {
                            if let Some(s) = c.as_mut() {
                                if s.write_all(buf).is_err() {
                                    *c = None;
                                }
                            }
                        }
                    }))
                } else {
                    Writer::None
                }
            }
            LinkSpec::Serial(path, baud) => {
                let path = path.display().to_string();
                let baud = *baud;
                // Open once now so a wrong device is a start-up error.
                let port = serialport::new(&path, baud)
                    .timeout(Duration::from_millis(100))
                    .open()
                    .map_err(|e| err(std::io::Error::other(e.to_string())))?;
                let current: Arc<Mutex<Option<Box<dyn serialport::SerialPort>>>> =
                    Arc::new(Mutex::new(port.try_clone().ok()));
                let (cur, c2, s2, tx) = (
                    current.clone(),
                    counters.clone(),
                    signing.clone(),
                    events.clone(),
                );
                thread::Builder::new()
                    .name(format!("serial-rx-{index}"))
                    .spawn(move || {
                        let mut parser = FrameParser::new();
                        let mut port = Some(port);
                        let mut delay = Duration::from_millis(100);
                        loop {
                            if let Some(mut p) = port.take() {
                                let r = read_stream(
                                    &mut p,
                                    s2.as_deref(),
                                    index,
                                    &tx,
                                    &c2,
                                    &mut parser,
                                );
                                if matches!(r, Ok(false)) {
                                    return;
                                }
                                let _ = tx.send(Event::Status {
                                    link: index,
                                    text: format!("serial {path} lost; reopening"),
                                });
                                if let Ok(mut c) = cur.lock() {
                                    *c = None;
                                }
                            }
                            backoff(&mut delay);
                            if let Ok(p) = serialport::new(&path, baud)
                                .timeout(Duration::from_millis(100))
                                .open()
                            {
                                delay = Duration::from_millis(100);
                                if let Ok(mut c) = cur.lock() {
                                    *c = p.try_clone().ok();
                                }
                                port = Some(p);
                            }
                        }
                    })
                    .map_err(err)?;
                if output {
                    Writer::Queue(spawn_writer(format!("serial-tx-{index}"), move |buf| {
                        if let Ok(mut c) = current.lock() {
                            if let Some(p) = c.as_mut() {
                                if p.write_all(buf).is_err() {
                                    *c = None;
                                }
                            }
                        }
                    }))
                } else {
                    Writer::None
                }
            }
            LinkSpec::Stdin => {
                let (c2, s2, tx) = (counters.clone(), signing.clone(), events.clone());
                thread::Builder::new()
                    .name("stdin-rx".into())
                    .spawn(move || {
                        let mut parser = FrameParser::new();
                        let stdin = std::io::stdin();
                        let mut lock = stdin.lock();
                        let _ = read_stream(&mut lock, s2.as_deref(), index, &tx, &c2, &mut parser);
                        let _ = tx.send(Event::Eof { link: index });
                    })
                    .map_err(err)?;
                Writer::None
            }
            LinkSpec::Stdout => Writer::Queue(spawn_writer("stdout-tx".into(), move |buf| {
                let mut o = std::io::stdout().lock();
                let _ = o.write_all(buf);
                let _ = o.flush();
            })),
        };
        Ok(Link {
            spec,
            input,
            output,
            counters,
            writer,
        })
    }

    /// Sends one frame; returns false when it could not be sent (counted by the caller).
    /// Never blocks.
    pub fn send(&self, bytes: &[u8]) -> bool {
        match &self.writer {
            Writer::Udp { sock, peers } => {
                let mut peers = match peers.lock() {
                    Ok(p) => p,
                    Err(_) => return false,
                };
                let mut any = false;
                let mut all = true;
                for p in peers.live(Instant::now()) {
                    any = true;
                    all &= sock.send_to(bytes, p).is_ok();
                }
                any && all
            }
            Writer::Queue(q) => match q.try_send(bytes.to_vec()) {
                Ok(()) => true,
                Err(TrySendError::Full(_)) | Err(TrySendError::Disconnected(_)) => false,
            },
            Writer::None => true,
        }
    }

    /// A snapshot of this link's counters.
    pub fn counters(&self) -> LinkCounters {
        self.counters.lock().map(|c| *c).unwrap_or_default()
    }
}

/// Opens every link; a link named both as input and output is opened once and shared.
pub fn open_all(
    inputs: &[LinkSpec],
    outputs: &[LinkSpec],
    events: SyncSender<Event>,
    opts: &LinkOptions,
) -> Result<Vec<Link>, LinkError> {
    let mut specs: Vec<(LinkSpec, bool, bool)> = Vec::new();
    for (s, is_in) in inputs
        .iter()
        .map(|s| (s, true))
        .chain(outputs.iter().map(|s| (s, false)))
    {
        match specs.iter_mut().find(|(x, _, _)| x == s) {
            Some(e) => {
                if is_in {
                    e.1 = true
                } else {
                    e.2 = true
                }
            }
            None => specs.push((s.clone(), is_in, !is_in)),
        }
    }
    specs
        .into_iter()
        .enumerate()
        .map(|(i, (s, inp, out))| Link::open(s, inp, out, i, events.clone(), opts))
        .collect()
}

/// The peers a UDP link sends to now (empty for other links); for tests and the log.
impl Link {
    /// Addresses of the live UDP peers.
    pub fn peers(&self) -> Vec<SocketAddr> {
        match &self.writer {
            Writer::Udp { peers, .. } => peers
                .lock()
                .map(|mut p| p.live(Instant::now()).copied().collect())
                .unwrap_or_default(),
            _ => Vec::new(),
        }
    }
}

/// Monotonic seconds since `start`.
pub fn secs_since(start: Instant, t: Instant) -> f64 {
    t.saturating_duration_since(start).as_secs_f64()
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let spec = LinkSpec::UdpIn(a(0));
        // Bind to an ephemeral port: open on port 0 and read the address back.
        let sock = UdpSocket::bind(a(0)).unwrap();
        let port = sock.local_addr().unwrap().port();
        drop(sock);
        let spec = match spec {
            LinkSpec::UdpIn(_) => LinkSpec::UdpIn(a(port)),
            s => s,
        };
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
