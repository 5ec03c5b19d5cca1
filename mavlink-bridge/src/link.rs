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
        peers: Arc<Mutex<Vec<SocketAddr>>>,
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

/// Asks the kernel for a 4 MB receive buffer (capped by net.core.rmem_max): a burst of
/// datagrams while the process is descheduled then waits instead of being dropped.
fn big_receive_buffer(sock: &UdpSocket) {
    use std::os::fd::AsRawFd;
    let size: libc::c_int = 4 << 20;
    // SAFETY: a valid socket fd and a pointer to a c_int of the right length.
    unsafe {
        libc::setsockopt(
            sock.as_raw_fd(),
            libc::SOL_SOCKET,
            libc::SO_RCVBUF,
            &size as *const libc::c_int as *const libc::c_void,
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        );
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
        signing: Option<Arc<SigningData>>,
    ) -> Result<Link, LinkError> {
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
                big_receive_buffer(&sock);
                let peers = Arc::new(Mutex::new(if is_in { Vec::new() } else { vec![*addr] }));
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
                            match rsock.recv_from(&mut buf) {
                                Ok((n, from)) => {
                                    if is_in {
                                        if let Ok(mut p) = p2.lock() {
                                            if !p.contains(&from) {
                                                if p.len() >= MAX_PEERS {
                                                    p.remove(0);
                                                }
                                                p.push(from);
                                            }
                                        }
                                    }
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
                let peers = match peers.lock() {
                    Ok(p) => p,
                    Err(_) => return false,
                };
                if peers.is_empty() {
                    return false;
                }
                let mut all = true;
                for p in peers.iter() {
                    all &= sock.send_to(bytes, p).is_ok();
                }
                all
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
    signing: Option<Arc<SigningData>>,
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
        .map(|(i, (s, inp, out))| Link::open(s, inp, out, i, events.clone(), signing.clone()))
        .collect()
}

/// Monotonic seconds since `start`.
pub fn secs_since(start: Instant, t: Instant) -> f64 {
    t.saturating_duration_since(start).as_secs_f64()
}
