//! Generates the Rust dialect from xml/mavlink/auvnav.xml.
use std::path::PathBuf;

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let xml_dir = manifest.join("../../xml/mavlink");
    let top = xml_dir.join("auvnav.xml");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it"));
    // mavlink-bindgen only emits rerun-if-changed for the top-level file: list every XML.
    for e in std::fs::read_dir(&xml_dir)
        .expect("xml/mavlink exists")
        .flatten()
    {
        println!("cargo:rerun-if-changed={}", e.path().display());
    }
    if let Err(e) =
        mavlink_bindgen::generate(mavlink_bindgen::XmlDefinitions::Files(vec![top]), &out)
    {
        panic!("mavlink-bindgen failed: {e}");
    }
}
