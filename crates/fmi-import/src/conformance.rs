//! Checks of the standard's call sequences that hold for every FMU of the project, written
//! once and called from each FMU crate's tests.

use crate::{Fmu, OK};

/// Issue 18, F1: a state saved after `fmi2SetupExperiment(startTime = 0.5)` and before
/// initialization (in the instantiated state, and again in initialization mode) is set
/// back, serialized and deserialized, and the deserialized state continues in another
/// instance from the start time (`fmi2SetFMUstate` and `fmi2DeSerializeFMUstate` agree).
/// Panics with the FMU's messages on the first call that is not fmi2OK.
pub fn state_saved_before_initialization_round_trips(fmu: &Fmu, h: f64) {
    for enter in [false, true] {
        let inst = fmu.instantiate("f1");
        assert_eq!(inst.setup(None, 0.5, None), OK);
        if enter {
            assert_eq!(inst.enter_init(), OK);
        }
        let (st, mut state) = inst.get_state();
        assert_eq!(st, OK, "{}", inst.all_messages());
        assert_eq!(inst.set_state(&state), OK, "{}", inst.all_messages());
        let (st, bytes) = inst.serialize(&state);
        assert_eq!(st, OK, "{}", inst.all_messages());
        let (st, mut back) = inst.deserialize(&bytes);
        assert_eq!(st, OK, "{}", inst.all_messages());
        // The deserialized state continues: initialization at the start time 0.5 s.
        let other = fmu.instantiate("f1 other");
        assert_eq!(other.set_state(&back), OK, "{}", other.all_messages());
        if !enter {
            assert_eq!(other.enter_init(), OK);
        }
        assert_eq!(other.exit_init(), OK, "{}", other.all_messages());
        assert_eq!(other.do_step(0.5, h), OK, "{}", other.all_messages());
        inst.free_state(&mut state);
        inst.free_state(&mut back);
    }
}
