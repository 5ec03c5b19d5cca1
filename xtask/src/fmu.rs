//! `cargo xtask fmu`: builds the fmu cdylib (release) and packages target/fmu/AuvNavMission.fmu
//! and target/fmu/AuvNavFilter.fmu, each with modelDescription.xml (from the model's variable
//! table, checked), `binaries/linux64/<modelIdentifier>.so`, documentation/index.html and the
//! scenario files under resources/.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use zip::write::SimpleFileOptions;

/// The workspace root (xtask lives one level below it).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask has a parent directory")
        .to_path_buf()
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"))
}

const NOTES: &str = "<h2>Choices</h2><ul>\
<li>Co-Simulation only; one shared library serves both FMUs, the model is chosen by the GUID.</li>\
<li>Internal time is t0 + n&middot;h over each run of equal steps; communication points are checked \
against it with a relative tolerance of 1e-9 (importer rounding jitter).</li>\
<li>Each sensor channel carries its sample time <code>&lt;channel&gt;.t</code>; the filter FMU fuses a \
channel only when its time moved forward, so a held value is never fused twice. Simultaneous samples \
are fused in one fixed channel order in both FMUs.</li>\
<li>NaN and infinite inputs are refused with fmi2Error; outputs are never NaN.</li>\
<li>FMU state: canGetAndSetFMUstate and canSerializeFMUstate; the serialized form is \
<code>AUVNAVFS</code>, format version (u32 LE), payload length (u64 LE), postcard payload \
(model name, lifecycle phase, variable values, simulation and filter with their random generators).</li>\
<li>Scenario parameter: <code>paper</code>, <code>field</code>, a file in resources/ or a path.</li>\
</ul>";

/// Builds and packages both FMUs; returns the paths of the .fmu files written.
pub fn build() -> Result<Vec<PathBuf>, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(root())
        .args(["build", "--release", "-p", "auvnav-fmu", "--lib"])
        .status()
        .map_err(|e| format!("running cargo build: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build -p auvnav-fmu failed: {status}"));
    }
    let so = target_dir().join("release").join("libauvnav_fmu.so");
    let binary = stripped(&so)?;
    let scen_dir = root().join("model").join("scenarios");
    let mut scenarios = Vec::new();
    for e in std::fs::read_dir(&scen_dir).map_err(|e| format!("{}: {e}", scen_dir.display()))? {
        let p = e.map_err(|e| e.to_string())?.path();
        if p.extension().is_some_and(|x| x == "toml") {
            let name = p.file_name().expect("file").to_string_lossy().into_owned();
            let text = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            scenarios.push((name, text));
        }
    }
    scenarios.sort();
    let out_dir = target_dir().join("fmu");
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let mut written = Vec::new();
    for (id, md) in auvnav_fmu::all_model_descriptions() {
        md.check().map_err(|e| format!("{id}: {e}"))?;
        let xml = md.to_xml().map_err(|e| format!("{id}: {e}"))?;
        let doc = auvnav_fmu::documentation_html(&md, NOTES);
        let path = out_dir.join(format!("{id}.fmu"));
        write_zip(
            &path,
            &[
                ("modelDescription.xml".to_string(), xml.as_bytes()),
                (format!("binaries/linux64/{id}.so"), &binary),
                ("documentation/index.html".to_string(), doc.as_bytes()),
            ],
            &scenarios,
        )
        .map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// The library without its debug sections (the release profile keeps line tables for
/// profiling; importers extract the binary on every run, 11 MB -> ~1.3 MB). Falls back to the
/// unstripped library when `strip` is not installed.
fn stripped(so: &Path) -> Result<Vec<u8>, String> {
    let tmp = so.with_extension("stripped.so");
    let ok = Command::new("strip")
        .arg("--strip-debug")
        .arg("-o")
        .arg(&tmp)
        .arg(so)
        .status()
        .is_ok_and(|s| s.success());
    let from = if ok { tmp.as_path() } else { so };
    let bytes = std::fs::read(from).map_err(|e| format!("{}: {e}", from.display()))?;
    let _ = std::fs::remove_file(&tmp);
    Ok(bytes)
}

fn write_zip(
    path: &Path,
    files: &[(String, &[u8])],
    resources: &[(String, Vec<u8>)],
) -> Result<(), Box<dyn std::error::Error>> {
    let tmp = path.with_extension("fmu.tmp");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&tmp)?);
    let opts = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, data) in files {
        z.start_file(name.as_str(), opts)?;
        z.write_all(data)?;
    }
    for (name, data) in resources {
        z.start_file(format!("resources/{name}"), opts)?;
        z.write_all(data)?;
    }
    z.finish()?;
    std::fs::rename(&tmp, path)?;
    Ok(())
}
