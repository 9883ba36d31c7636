//! A panic inside the FMI 3.0 FMU never crosses the C boundary: it becomes fmi3Fatal, with
//! a log line, and the instance then refuses everything but fmi3FreeInstance.
//!
//! The panic comes from the FMI 3.0 layer's test hook (crates/fmi3/src/glue.rs; debug
//! builds, or the feature `fmi-test-hooks`, with which tools/test.sh runs this file): the
//! environment variable SERVOVALVE_FMI_TEST_PANIC, read when an instance is created,
//! names the function that must panic. A build without the hook (the shipped one) must
//! ignore the variable, which the second test checks. Only one of the two runs in a given
//! build, so they never race. The exports are called directly (this crate is also an rlib).

use std::ffi::{c_void, CStr, CString};

use fmi3::ffi::*;
use servovalve::variables::vr;
use servovalve_fmu3::fmi3_exports::*;

const HOOK: &str = "SERVOVALVE_FMI_TEST_PANIC";
const HOOKED: bool = cfg!(any(debug_assertions, feature = "fmi-test-hooks"));

type Log = Vec<(fmi3Status, String, String)>;

unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let log = unsafe { &mut *(env as *mut Log) };
    let text = |p| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.push((status, text(category), text(message)));
}

/// A Co-Simulation instance logging into `log`, initialized at t = 0 (Step Mode).
fn instance(name: &str, log: &mut Log) -> fmi3Instance {
    let name = CString::new(name).unwrap();
    let token = CString::new(servovalve::variables::GUID).unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            log as *mut Log as *mut c_void,
            Some(log_message),
            None,
        )
    };
    assert!(!c.is_null(), "{log:?}");
    unsafe {
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            fmi3OK
        );
        assert_eq!(fmi3ExitInitializationMode(c), fmi3OK);
    }
    c
}

fn step(c: fmi3Instance) -> fmi3Status {
    let (mut event, mut terminate, mut early, mut last) = (true, true, true, -1.0);
    unsafe {
        fmi3DoStep(
            c,
            0.0,
            1e-4,
            false,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
    }
}

#[test]
#[cfg_attr(
    not(any(debug_assertions, feature = "fmi-test-hooks")),
    ignore = "needs the panic test hook: a debug build, or --features fmi-test-hooks (tools/test.sh runs it so)"
)]
#[allow(clippy::assertions_on_constants)]
fn a_panic_becomes_fmi3_fatal_and_only_free_is_accepted_after_it() {
    assert!(HOOKED);
    let (mut hooked_log, mut normal_log) = (Log::new(), Log::new());
    std::env::set_var(HOOK, "fmi3DoStep");
    let hooked = instance("hooked", &mut hooked_log);
    std::env::remove_var(HOOK);
    let normal = instance("normal", &mut normal_log);
    assert_eq!(step(hooked), fmi3Fatal, "{hooked_log:?}");
    let fatal: Vec<_> = hooked_log.iter().filter(|e| e.0 == fmi3Fatal).collect();
    assert_eq!(fatal.len(), 1, "{hooked_log:?}");
    assert!(
        fatal[0].2.contains("fmi3DoStep") && fatal[0].2.contains("panic"),
        "{fatal:?}"
    );
    assert_eq!(fatal[0].1, "logStatusFatal");
    // Fatal: everything is refused, even what Error would allow.
    let mut x = [0.0];
    let status = unsafe { fmi3GetFloat64(hooked, [vr::x_s].as_ptr(), 1, x.as_mut_ptr(), 1) };
    assert_eq!(status, fmi3Error);
    assert_eq!(unsafe { fmi3Reset(hooked) }, fmi3Error);
    assert!(
        hooked_log
            .iter()
            .any(|e| e.2 == "fmi3Reset called in state Fatal"),
        "{hooked_log:?}"
    );
    // The other instance, created without the variable, is unaffected.
    assert_eq!(step(normal), fmi3OK, "{normal_log:?}");
    unsafe {
        fmi3FreeInstance(hooked);
        fmi3FreeInstance(normal);
    }
}

#[test]
#[cfg_attr(
    any(debug_assertions, feature = "fmi-test-hooks"),
    ignore = "checks the build without the test hook (the shipped one): cargo test --release"
)]
fn the_shipped_build_ignores_the_panic_variable_and_fills_the_out_arguments() {
    let mut log = Log::new();
    std::env::set_var(HOOK, "fmi3DoStep");
    let c = instance("shipped", &mut log);
    std::env::remove_var(HOOK);
    let (mut event, mut terminate, mut early, mut last) = (true, true, true, -1.0);
    let status = unsafe {
        fmi3DoStep(
            c,
            0.0,
            1e-4,
            false,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
    };
    assert_eq!(status, fmi3OK, "{log:?}");
    assert_eq!((event, terminate, early, last), (false, false, false, 1e-4));
    let version = unsafe { CStr::from_ptr(fmi3GetVersion()) };
    assert_eq!(version.to_str().unwrap(), "3.0");
    unsafe { fmi3FreeInstance(c) };
}
