//! `cargo xtask fmu`: builds the fmu cdylib (release) and packages target/fmu/AuvNavMission.fmu
//! and target/fmu/AuvNavFilter.fmu, each with modelDescription.xml (from the model's variable
//! table, checked), `binaries/linux64/<modelIdentifier>.so`, documentation/index.html and the
//! scenario files under resources/; beside them, the in-process figures of the mission FMU's
//! default run ([`IN_PROCESS_REFERENCE`]) that the fmpy test compares with.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus};

use auvnav_xml::fmi2::XmlError;
use zip::write::SimpleFileOptions;

/// Why the FMUs could not be packaged.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// cargo could not be started.
    #[error("could not start {cargo} build -p auvnav-fmu: {source}")]
    Spawn {
        /// The cargo executable.
        cargo: String,
        /// Why.
        source: std::io::Error,
    },
    /// The fmu library did not build.
    #[error("cargo build --release -p auvnav-fmu --lib failed ({0})")]
    Build(ExitStatus),
    /// A file or folder could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A model description failed its check or did not serialise.
    #[error("{id}: {source}")]
    ModelDescription {
        /// The model identifier.
        id: &'static str,
        /// Why.
        source: XmlError,
    },
    /// The .fmu archive could not be written.
    #[error("{}: {source}", path.display())]
    Zip {
        /// The .fmu being written.
        path: PathBuf,
        /// Why.
        source: zip::result::ZipError,
    },
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> FmuError + '_ {
    move |source| FmuError::Io {
        path: path.to_path_buf(),
        source,
    }
}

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
pub fn build() -> Result<Vec<PathBuf>, FmuError> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(&cargo)
        .current_dir(root())
        .args(["build", "--release", "-p", "auvnav-fmu", "--lib"])
        .status()
        .map_err(|source| FmuError::Spawn {
            cargo: cargo.clone(),
            source,
        })?;
    if !status.success() {
        return Err(FmuError::Build(status));
    }
    let so = target_dir().join("release").join("libauvnav_fmu.so");
    let binary = stripped(&so)?;
    let scen_dir = root().join("model").join("scenarios");
    let mut scenarios = Vec::new();
    for e in std::fs::read_dir(&scen_dir).map_err(io(&scen_dir))? {
        let p = e.map_err(io(&scen_dir))?.path();
        if p.extension().is_some_and(|x| x == "toml") {
            let name = p.file_name().expect("file").to_string_lossy().into_owned();
            let text = std::fs::read(&p).map_err(io(&p))?;
            scenarios.push((name, text));
        }
    }
    scenarios.sort();
    let out_dir = target_dir().join("fmu");
    std::fs::create_dir_all(&out_dir).map_err(io(&out_dir))?;
    let mut written = Vec::new();
    for (id, md) in auvnav_fmu::all_model_descriptions() {
        let described = |source| FmuError::ModelDescription { id, source };
        md.check().map_err(described)?;
        let xml = md.to_xml().map_err(described)?;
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
        )?;
        if id == <auvnav_fmu::mission::Mission as auvnav_fmu::instance::Model>::NAME {
            write_in_process_reference(&path, &md.guid)?;
        }
        written.push(path);
    }
    Ok(written)
}

/// The file beside the FMUs with the in-process run of the mission FMU's default experiment
/// (see [`write_in_process_reference`]).
pub const IN_PROCESS_REFERENCE: &str = "AuvNavMission.in-process.csv";

/// Steps of the reference run: 20 s at the FMU's default step.
const REFERENCE_STEPS: usize = 1000;
const REFERENCE_STEP: f64 = 0.02;

/// Writes the figures pytest compares fmpy's run of the mission FMU with: the same mission
/// run in process by `auvnav_model::mission::Mission` (the paper scenario, seed 1, the FMU's
/// defaults, 0.02 s steps for 20 s; `tests/tests/fmu_importer.rs` checks the FMU equals this
/// run to the bit through two Rust importers), every truth and estimate state at t = 0 and after
/// each step, values in Rust's shortest round-trip form. The first line names the FMU it was
/// made for — its GUID, byte size and modification time in ns — so a reader can refuse figures
/// left over from another build.
fn write_in_process_reference(fmu: &Path, guid: &str) -> Result<(), FmuError> {
    use auvnav_model::mission::Mission;
    use auvnav_model::state::NAMES;

    let meta = std::fs::metadata(fmu).map_err(io(fmu))?;
    let mtime_ns = meta
        .modified()
        .map_err(io(fmu))?
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let mut mission = Mission::paper_default(REFERENCE_STEP);
    let mut text = format!(
        "# in-process run of {}: guid={guid} size={} mtime_ns={mtime_ns}\ntime",
        fmu.file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        meta.len()
    );
    for prefix in ["truth", "est"] {
        for n in NAMES {
            text.push_str(&format!(",{prefix}.{n}"));
        }
    }
    text.push('\n');
    for k in 0..=REFERENCE_STEPS {
        let t = k as f64 * REFERENCE_STEP;
        if k > 0 {
            mission.step_to(t);
        }
        text.push_str(&format!("{t:?}"));
        let truth = mission.truth().vehicle;
        let est = mission.estimate().state;
        for v in truth.iter().chain(est.iter()) {
            text.push_str(&format!(",{v:?}"));
        }
        text.push('\n');
    }
    let out = fmu.with_file_name(IN_PROCESS_REFERENCE);
    std::fs::write(&out, text).map_err(io(&out))
}

/// The library without its debug sections (the release profile keeps line tables for
/// profiling; importers extract the binary on every run, 11 MB -> ~1.3 MB). Falls back to the
/// unstripped library when `strip` is not installed.
fn stripped(so: &Path) -> Result<Vec<u8>, FmuError> {
    let tmp = so.with_extension("stripped.so");
    let ok = Command::new("strip")
        .arg("--strip-debug")
        .arg("-o")
        .arg(&tmp)
        .arg(so)
        .status()
        .is_ok_and(|s| s.success());
    let from = if ok { tmp.as_path() } else { so };
    let bytes = std::fs::read(from).map_err(io(from))?;
    let _ = std::fs::remove_file(&tmp);
    Ok(bytes)
}

/// Writes the archive next to `path` and renames it into place, so an interrupted run never
/// leaves a half-written .fmu behind.
fn write_zip(
    path: &Path,
    files: &[(String, &[u8])],
    resources: &[(String, Vec<u8>)],
) -> Result<(), FmuError> {
    let tmp = path.with_extension("fmu.tmp");
    let zip_err = |source| FmuError::Zip {
        path: path.to_path_buf(),
        source,
    };
    let mut z = zip::ZipWriter::new(std::fs::File::create(&tmp).map_err(io(&tmp))?);
    let opts = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let entries = files
        .iter()
        .map(|(name, data)| (name.clone(), *data))
        .chain(
            resources
                .iter()
                .map(|(name, data)| (format!("resources/{name}"), data.as_slice())),
        );
    for (name, data) in entries {
        z.start_file(name, opts).map_err(zip_err)?;
        z.write_all(data).map_err(io(&tmp))?;
    }
    z.finish().map_err(zip_err)?;
    std::fs::rename(&tmp, path).map_err(io(path))?;
    Ok(())
}
