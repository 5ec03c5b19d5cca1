//! An independent importer of the packaged FMUs (libloading + the FMI 2.0 C ABI, no code
//! shared with the FMU crate): unpacks target/fmu/AuvNavMission.fmu, runs it, and checks that
//! a serialized state restores into a fresh instance and continues bit-identically.
//!
//! A second test runs the same mission in process (`model::mission::Mission`, no FMU) and
//! checks the FMU's figures equal it to the bit.
//!
//! The FMUs come from `cargo xtask fmu` ($AUVNAV_FMU_DIR, default <repo>/target/fmu).
//! `cargo xtask test` packages them first and sets AUVNAV_FMU_DIR; a missing FMU fails the
//! tests with the command that packages it.

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::io::Read;
use std::path::{Path, PathBuf};

type Comp = *mut c_void;

#[repr(C)]
struct Callbacks {
    logger: *const c_void,
    allocate: *const c_void,
    free: *const c_void,
    step_finished: *const c_void,
    env: *mut c_void,
}

impl Callbacks {
    /// All callbacks null, as a minimal or careless importer passes them: the FMU must not
    /// call through a null pointer (these tests would crash if it did).
    fn none() -> Self {
        Self {
            logger: std::ptr::null(),
            allocate: std::ptr::null(),
            free: std::ptr::null(),
            step_finished: std::ptr::null(),
            env: std::ptr::null_mut(),
        }
    }
}

struct Api {
    _lib: libloading::Library,
    instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const Callbacks,
        c_int,
        c_int,
    ) -> Comp,
    free_instance: unsafe extern "C" fn(Comp),
    setup: unsafe extern "C" fn(Comp, c_int, f64, f64, c_int, f64) -> c_int,
    enter: unsafe extern "C" fn(Comp) -> c_int,
    exit: unsafe extern "C" fn(Comp) -> c_int,
    do_step: unsafe extern "C" fn(Comp, f64, f64, c_int) -> c_int,
    get_real: unsafe extern "C" fn(Comp, *const c_uint, usize, *mut f64) -> c_int,
    get_state: unsafe extern "C" fn(Comp, *mut *mut c_void) -> c_int,
    set_state: unsafe extern "C" fn(Comp, *mut c_void) -> c_int,
    free_state: unsafe extern "C" fn(Comp, *mut *mut c_void) -> c_int,
    state_size: unsafe extern "C" fn(Comp, *mut c_void, *mut usize) -> c_int,
    serialize: unsafe extern "C" fn(Comp, *mut c_void, *mut u8, usize) -> c_int,
    deserialize: unsafe extern "C" fn(Comp, *const u8, usize, *mut *mut c_void) -> c_int,
    terminate: unsafe extern "C" fn(Comp) -> c_int,
    version: unsafe extern "C" fn() -> *const c_char,
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn fmu_dir() -> PathBuf {
    std::env::var_os("AUVNAV_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("target/fmu"))
}

/// The packaged mission FMU. Missing is a failure, never a silent pass: these tests are
/// the guard that the FMU equals the in-process run.
fn packaged_mission_fmu() -> PathBuf {
    let fmu = fmu_dir().join("AuvNavMission.fmu");
    assert!(
        fmu.is_file(),
        "{} is missing: package the FMUs first with `cargo xtask fmu` (`cargo xtask test` does)",
        fmu.display()
    );
    fmu
}

/// Unpacks an FMU; returns (directory, modelDescription text).
fn unpack(fmu: &Path, tag: &str) -> (PathBuf, String) {
    let dir = std::env::temp_dir().join(format!(
        "auvnav-importer-{}-{tag}-{}",
        std::process::id(),
        fmu.file_stem().unwrap().to_string_lossy()
    ));
    let mut z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    z.extract(&dir).unwrap();
    let mut md = String::new();
    z.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut md)
        .unwrap();
    (dir, md)
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    Some(&tag[i..i + tag[i..].find('"')?])
}

/// value references by name, read from the XML with plain string search (independent of
/// the FMU's own XML crate).
fn value_refs(md: &str) -> std::collections::HashMap<String, u32> {
    md.split("<ScalarVariable")
        .skip(1)
        .map(|t| {
            (
                attr(t, "name").unwrap().to_string(),
                attr(t, "valueReference").unwrap().parse().unwrap(),
            )
        })
        .collect()
}

fn load(dir: &Path, id: &str) -> Api {
    let so = dir.join("binaries/linux64").join(format!("{id}.so"));
    // SAFETY: loading the FMU's library and looking up FMI 2.0 functions with their C signatures.
    unsafe {
        let lib = libloading::Library::new(&so).unwrap();
        macro_rules! f {
            ($n:literal) => {
                *lib.get(concat!($n, "\0").as_bytes())
                    .unwrap_or_else(|e| panic!("{}: {e}", $n))
            };
        }
        Api {
            instantiate: f!("fmi2Instantiate"),
            free_instance: f!("fmi2FreeInstance"),
            setup: f!("fmi2SetupExperiment"),
            enter: f!("fmi2EnterInitializationMode"),
            exit: f!("fmi2ExitInitializationMode"),
            do_step: f!("fmi2DoStep"),
            get_real: f!("fmi2GetReal"),
            get_state: f!("fmi2GetFMUstate"),
            set_state: f!("fmi2SetFMUstate"),
            free_state: f!("fmi2FreeFMUstate"),
            state_size: f!("fmi2SerializedFMUstateSize"),
            serialize: f!("fmi2SerializeFMUstate"),
            deserialize: f!("fmi2DeSerializeFMUstate"),
            terminate: f!("fmi2Terminate"),
            version: f!("fmi2GetVersion"),
            _lib: lib,
        }
    }
}

const NAMES: [&str; 6] = [
    "truth.x",
    "truth.y",
    "truth.psi",
    "est.x",
    "est.y",
    "est.sigma.x",
];
const H: f64 = 0.02;

#[test]
fn rust_importer_runs_the_mission_fmu_and_restores_serialized_state() {
    let fmu = packaged_mission_fmu();
    let (dir, md) = unpack(&fmu, "importer");
    let guid = CString::new(attr(&md, "guid").unwrap()).unwrap();
    let refs = value_refs(&md);
    let vrs: Vec<c_uint> = NAMES.iter().map(|n| refs[*n]).collect();
    let api = load(&dir, "AuvNavMission");
    let res = CString::new(format!("file://{}", dir.join("resources").display())).unwrap();
    let cb = Callbacks::none();
    // SAFETY: the FMI 2.0 calling sequence on one instance.
    unsafe {
        assert_eq!(CStr::from_ptr((api.version)()).to_str().unwrap(), "2.0");
        let new = |name: &str| {
            let n = CString::new(name).unwrap();
            let c = (api.instantiate)(n.as_ptr(), 1, guid.as_ptr(), res.as_ptr(), &cb, 0, 0);
            assert!(!c.is_null());
            c
        };
        let bad = CString::new("{wrong}").unwrap();
        let n = CString::new("x").unwrap();
        assert!((api.instantiate)(n.as_ptr(), 1, bad.as_ptr(), res.as_ptr(), &cb, 0, 0).is_null());

        let c = new("rust-importer");
        assert_eq!((api.setup)(c, 0, 0.0, 0.0, 1, 20.0), 0);
        assert_eq!((api.enter)(c), 0);
        assert_eq!((api.exit)(c), 0);
        let mut rows = Vec::new();
        let mut row = vec![0.0; NAMES.len()];
        assert_eq!(
            (api.get_real)(c, vrs.as_ptr(), vrs.len(), row.as_mut_ptr()),
            0
        );
        rows.push((0.0, row.clone()));
        let mut state = std::ptr::null_mut();
        let mut blob = Vec::new();
        for k in 0..1000 {
            let t = k as f64 * H;
            if k == 500 {
                assert_eq!((api.get_state)(c, &mut state), 0);
                let mut size = 0;
                assert_eq!((api.state_size)(c, state, &mut size), 0);
                blob = vec![0u8; size];
                assert_eq!((api.serialize)(c, state, blob.as_mut_ptr(), size), 0);
            }
            assert_eq!((api.do_step)(c, t, H, 1), 0, "doStep at {t}");
            assert_eq!(
                (api.get_real)(c, vrs.as_ptr(), vrs.len(), row.as_mut_ptr()),
                0
            );
            assert!(row.iter().all(|x| x.is_finite()));
            rows.push(((k + 1) as f64 * H, row.clone()));
        }
        // A fresh instance from the serialized state continues exactly.
        let d = new("restored");
        let mut restored = std::ptr::null_mut();
        assert_eq!(
            (api.deserialize)(d, blob.as_ptr(), blob.len(), &mut restored),
            0
        );
        assert_eq!((api.set_state)(d, restored), 0);
        for k in 500..1000 {
            assert_eq!((api.do_step)(d, k as f64 * H, H, 1), 0);
            assert_eq!(
                (api.get_real)(d, vrs.as_ptr(), vrs.len(), row.as_mut_ptr()),
                0
            );
            let want = &rows[k + 1].1;
            assert!(
                row.iter()
                    .zip(want)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "t = {}",
                (k + 1) as f64 * H
            );
        }
        assert_eq!((api.free_state)(c, &mut state), 0);
        assert_eq!((api.free_state)(d, &mut restored), 0);
        assert_eq!((api.terminate)(c), 0);
        (api.free_instance)(c);
        (api.free_instance)(d);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The paper mission through the FMU equals the same mission run in process by
/// `model::mission::Mission` (seed 1, the scenario's filter, 0.02 s steps), to the bit.
#[test]
fn fmu_figures_equal_the_in_process_run() {
    use auvnav_model::mission::Mission;

    let fmu = packaged_mission_fmu();
    let (dir, md) = unpack(&fmu, "in-process");
    let guid = CString::new(attr(&md, "guid").unwrap()).unwrap();
    let refs = value_refs(&md);
    let names: Vec<String> = ["truth", "est"]
        .iter()
        .flat_map(|p| {
            auvnav_model::state::NAMES
                .iter()
                .map(move |n| format!("{p}.{n}"))
        })
        .collect();
    let vrs: Vec<c_uint> = names.iter().map(|n| refs[n.as_str()]).collect();
    let api = load(&dir, "AuvNavMission");
    let cb = Callbacks::none();

    let mut mission = Mission::paper_default(H);
    // SAFETY: the FMI 2.0 calling sequence on one instance.
    unsafe {
        let n = CString::new("in-process-check").unwrap();
        let c = (api.instantiate)(n.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert!(!c.is_null());
        assert_eq!((api.setup)(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!((api.enter)(c), 0);
        assert_eq!((api.exit)(c), 0);
        let mut row = vec![0.0; vrs.len()];
        for k in 0..1000 {
            let t_end = (k + 1) as f64 * H;
            assert_eq!((api.do_step)(c, k as f64 * H, H, 1), 0);
            assert_eq!(
                (api.get_real)(c, vrs.as_ptr(), vrs.len(), row.as_mut_ptr()),
                0
            );
            mission.step_to(t_end);
            let want: Vec<f64> = mission
                .truth()
                .vehicle
                .iter()
                .chain(mission.estimate().state.iter())
                .copied()
                .collect();
            for (i, (a, b)) in row.iter().zip(&want).enumerate() {
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "{} at t = {t_end}: FMU {a}, in process {b}",
                    names[i]
                );
            }
        }
        (api.free_instance)(c);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
