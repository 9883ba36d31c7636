//! servovalve-study (`publish = false`): the project's own studies of its analysis, not
//! part of the public library. Depends on servovalve-ident, servovalve-bench and
//! servovalve-data.
//!
//! - [`blind`]: the blind study of the diagnosis (hidden effects, data made through another
//!   path than the fit, perturbed base parameters), shared by its example and CI test.
//! - [`accuracy`]: the accuracy of the fast sine test against its converged reference.
#![forbid(unsafe_code)]
#![allow(clippy::needless_range_loop)]
// The spec's names (p_S, Q_LE, K_I, ...) are kept everywhere, case included.
#![allow(non_snake_case)]

pub mod accuracy;
pub mod blind;
