//! `stdin` (frames from a pipe: `auvnav-bridge simulate | auvnav-bridge --input stdin`; its end
//! ends the bridge) and `stdout`.

use std::io::Write;
use std::thread;

use super::stream::{self, Reader};
use super::{Event, Writer};
use crate::framing::FrameParser;

/// Reads frames from standard input until it closes.
pub(super) fn open_stdin(reader: Reader) -> std::io::Result<Writer> {
    thread::Builder::new()
        .name("stdin-rx".into())
        .spawn(move || {
            let mut parser = FrameParser::new();
            let stdin = std::io::stdin();
            let mut lock = stdin.lock();
            let _ = reader.read_stream(&mut lock, &mut parser);
            let _ = reader.tx.send(Event::Eof { link: reader.index });
        })?;
    Ok(Writer::None)
}

/// Writes frames to standard output.
pub(super) fn open_stdout() -> std::io::Result<Writer> {
    Ok(Writer::Queue(stream::queue("stdout-tx".into(), |buf| {
        let mut o = std::io::stdout().lock();
        let _ = o.write_all(buf);
        let _ = o.flush();
    })?))
}
