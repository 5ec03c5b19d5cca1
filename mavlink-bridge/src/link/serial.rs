//! `serial:DEVICE:BAUD`: opened at start-up (a wrong device is an error then) and reopened
//! through [`super::stream::reconnecting`] when it goes away.

use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use super::stream::{self, Current, Reader};
use super::Writer;

type Port = Box<dyn serialport::SerialPort>;

fn open_port(path: &str, baud: u32) -> std::io::Result<Port> {
    serialport::new(path, baud)
        .timeout(Duration::from_millis(100))
        .open()
        .map_err(std::io::Error::other)
}

/// Opens the device and starts its reader (and writer, for an output).
pub(super) fn open(
    path: &Path,
    baud: u32,
    output: bool,
    reader: Reader,
) -> std::io::Result<Writer> {
    let path = path.display().to_string();
    let port = open_port(&path, baud)?;
    let current: Current<Port> = Arc::new(Mutex::new(None));
    let index = reader.index;
    let p2 = path.clone();
    stream::reconnecting(
        format!("serial-rx-{index}"),
        reader,
        format!("serial {path}"),
        Some(port),
        move || open_port(&p2, baud),
        current.clone(),
    )?;
    stream::writer(output, format!("serial-tx-{index}"), current)
}
