//! TCP: `tcpin` serves any number of clients (each with its own parser, so streams never mix)
//! and forgets the ones that leave; `tcpout` connects and reconnects through
//! [`super::stream::reconnecting`].

use std::io::Write;
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::Duration;

use super::stream::{self, Current, Reader};
use super::Writer;
use crate::framing::FrameParser;

const WRITE_TIMEOUT: Duration = Duration::from_millis(200);

fn tune(s: &TcpStream) {
    let _ = s.set_nodelay(true);
    let _ = s.set_write_timeout(Some(WRITE_TIMEOUT));
}

/// `tcpin:ADDR`.
pub(super) fn open_in(addr: &SocketAddr, output: bool, reader: Reader) -> std::io::Result<Writer> {
    let listener = TcpListener::bind(addr)?;
    let clients: Arc<Mutex<Vec<TcpStream>>> = Arc::default();
    let cl = clients.clone();
    let index = reader.index;
    thread::Builder::new()
        .name(format!("tcp-accept-{index}"))
        .spawn(move || {
            for stream in listener.incoming().flatten() {
                let peer = stream
                    .peer_addr()
                    .map(|a| a.to_string())
                    .unwrap_or_default();
                tune(&stream);
                if let (Ok(w), Ok(mut c)) = (stream.try_clone(), cl.lock()) {
                    c.push(w);
                }
                reader.status(format!("client {peer} connected"));
                let r2 = reader.clone();
                let mut rs = stream;
                let _ = thread::Builder::new()
                    .name(format!("tcp-rx-{index}"))
                    .spawn(move || {
                        let mut parser = FrameParser::new();
                        let why = match r2.read_stream(&mut rs, &mut parser) {
                            Ok(_) => "closed".to_string(),
                            Err(e) => e.to_string(),
                        };
                        r2.status(format!("client {peer} left ({why})"));
                    });
            }
        })?;
    if !output {
        return Ok(Writer::None);
    }
    Ok(Writer::Queue(stream::queue(
        format!("tcp-tx-{index}"),
        move |buf| {
            if let Ok(mut c) = clients.lock() {
                c.retain_mut(|s| s.write_all(buf).is_ok());
            }
        },
    )?))
}

/// `tcpout:ADDR`.
pub(super) fn open_out(addr: &SocketAddr, output: bool, reader: Reader) -> std::io::Result<Writer> {
    let addr = *addr;
    let current: Current<TcpStream> = Arc::default();
    let index = reader.index;
    let connect = move || {
        let s = TcpStream::connect_timeout(&addr, Duration::from_secs(2))?;
        tune(&s);
        Ok(s)
    };
    stream::reconnecting(
        format!("tcp-connect-{index}"),
        reader,
        addr.to_string(),
        None,
        connect,
        current.clone(),
    )?;
    stream::writer(output, format!("tcp-tx-{index}"), current)
}
