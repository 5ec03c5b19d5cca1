//! `auvnav-bridge`: MAVLink sensor messages in, navigation estimates out.
fn main() {
    eprintln!("auvnav-bridge: not built yet");
    std::process::exit(2);
}
