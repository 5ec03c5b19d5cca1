//! What every transport shares: the reader context that turns bytes into [`Event`]s, the
//! bounded writer queue, and one reconnecting-stream loop for the transports that can go away
//! and come back (`tcpout`, `serial`): connect (with back-off 0.1 s doubling to 5 s), hand a
//! writer to the sending side, read until the stream ends, forget the writer, say so, retry.

use std::io::{Read, Write};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use mavlink_core::SigningData;

use super::{Event, SharedCounters, QUEUE};
use crate::framing::{Frame, FrameParser};

/// Where a link's reader threads deliver: its index, the core's channel, its counters and the
/// signing state.
#[derive(Clone)]
pub(super) struct Reader {
    pub index: usize,
    pub tx: SyncSender<Event>,
    pub counters: SharedCounters,
    pub signing: Option<Arc<SigningData>>,
}

impl Reader {
    /// Parses `data` (one datagram, or the next bytes of a stream) and sends every frame to
    /// the core; returns false when the core has gone.
    pub fn parse(&self, parser: &mut FrameParser, data: &[u8], datagram: bool) -> bool {
        let arrival = Instant::now();
        let mut alive = true;
        let (tx, link) = (&self.tx, self.index);
        let mut emit = |f: Frame| {
            let ev = Event::Frame {
                link,
                frame: Box::new(f),
                arrival,
            };
            if tx.send(ev).is_err() {
                alive = false;
            }
        };
        let signing = self.signing.as_deref();
        if datagram {
            parser.push_datagram(data, signing, &mut emit);
        } else {
            parser.push(data, signing, &mut emit);
        }
        if let Ok(mut c) = self.counters.lock() {
            *c = parser.counters;
        }
        alive
    }

    /// Reads a byte stream until it ends or fails; Ok(false) when the core has gone.
    pub fn read_stream<R: Read>(
        &self,
        r: &mut R,
        parser: &mut FrameParser,
    ) -> std::io::Result<bool> {
        let mut buf = [0u8; 4096];
        loop {
            match r.read(&mut buf) {
                Ok(0) => return Ok(true),
                Ok(n) => {
                    if !self.parse(parser, &buf[..n], false) {
                        return Ok(false);
                    }
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::Interrupted
                            | std::io::ErrorKind::WouldBlock
                            | std::io::ErrorKind::TimedOut
                    ) => {}
                Err(e) => return Err(e),
            }
        }
    }

    /// Tells the core (and its log) what happened to the link.
    pub fn status(&self, text: String) {
        let _ = self.tx.send(Event::Status {
            link: self.index,
            text,
        });
    }
}

/// The writing half of the current connection, if there is one.
pub(super) type Current<W> = Arc<Mutex<Option<W>>>;

/// A writer thread behind a bounded queue (sends never block the core; a full queue drops the
/// frame, counted by the caller).
pub(super) fn queue<F>(name: String, mut write: F) -> std::io::Result<SyncSender<Vec<u8>>>
where
    F: FnMut(&[u8]) + Send + 'static,
{
    let (tx, rx): (SyncSender<Vec<u8>>, Receiver<Vec<u8>>) = sync_channel(QUEUE);
    thread::Builder::new().name(name).spawn(move || {
        for buf in rx {
            write(&buf);
        }
    })?;
    Ok(tx)
}

/// A queue writing to the current connection; a failed write drops the connection's writer
/// (the reader notices the loss and reconnects).
pub(super) fn queue_to<W: Write + Send + 'static>(
    name: String,
    current: Current<W>,
) -> std::io::Result<SyncSender<Vec<u8>>> {
    queue(name, move |buf| {
        if let Ok(mut c) = current.lock() {
            if let Some(w) = c.as_mut() {
                if w.write_all(buf).is_err() {
                    *c = None;
                }
            }
        }
    })
}

/// The sending side of a stream link: a queue to the current connection, or none for an
/// input-only link.
pub(super) fn writer<W: Write + Send + 'static>(
    output: bool,
    name: String,
    current: Current<W>,
) -> std::io::Result<super::Writer> {
    Ok(if output {
        super::Writer::Queue(queue_to(name, current)?)
    } else {
        super::Writer::None
    })
}

/// A byte stream whose writing half can be split off.
pub(super) trait Duplex: Read + Send + 'static {
    /// The writing half.
    type Writer: Write + Send + 'static;
    /// A second handle for writing.
    fn writer(&self) -> std::io::Result<Self::Writer>;
}

impl Duplex for std::net::TcpStream {
    type Writer = std::net::TcpStream;
    fn writer(&self) -> std::io::Result<Self::Writer> {
        self.try_clone()
    }
}

impl Duplex for Box<dyn serialport::SerialPort> {
    type Writer = Box<dyn serialport::SerialPort>;
    fn writer(&self) -> std::io::Result<Self::Writer> {
        self.try_clone().map_err(std::io::Error::other)
    }
}

const FIRST_DELAY: Duration = Duration::from_millis(100);
const MAX_DELAY: Duration = Duration::from_secs(5);

/// Starts the reconnecting reader of a stream transport. `first` is an already open stream
/// (a serial device opened at start-up so a wrong path is an error then), `connect` opens the
/// next one, `label` names the peer in the log.
pub(super) fn reconnecting<S, C>(
    thread_name: String,
    reader: Reader,
    label: String,
    first: Option<S>,
    mut connect: C,
    current: Current<S::Writer>,
) -> std::io::Result<()>
where
    S: Duplex,
    C: FnMut() -> std::io::Result<S> + Send + 'static,
{
    thread::Builder::new().name(thread_name).spawn(move || {
        let mut parser = FrameParser::new();
        let mut next = first;
        let mut delay = FIRST_DELAY;
        loop {
            let mut s = match next.take() {
                Some(s) => s,
                None => match connect() {
                    Ok(s) => s,
                    Err(_) => {
                        thread::sleep(delay);
                        delay = (delay * 2).min(MAX_DELAY);
                        continue;
                    }
                },
            };
            delay = FIRST_DELAY;
            if let (Ok(w), Ok(mut c)) = (s.writer(), current.lock()) {
                *c = Some(w);
            }
            reader.status(format!("connected to {label}"));
            let r = reader.read_stream(&mut s, &mut parser);
            if let Ok(mut c) = current.lock() {
                *c = None;
            }
            if matches!(r, Ok(false)) {
                return;
            }
            reader.status(format!("{label} went away; reconnecting"));
            parser.reset();
            thread::sleep(delay);
        }
    })?;
    Ok(())
}
