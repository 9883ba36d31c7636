//! test-support: the helpers the project's tests share, written once (dev-only, never
//! shipped: a `[dev-dependencies]` entry, and a dependency of the dev-only importer
//! `crates/fmi-import`, whose conformance suite draws from [`rng`]).
//!
//! - [`rng`]: the two small seeded generators the tests draw from (xorshift64* and the
//!   MMIX linear congruential generator), so that every run checks the same cases;
//! - [`alloc`]: the counting global allocator of the no-allocation tests;
//! - [`diff`]: central differences with the one-sided pair, which flags a kink of the
//!   model inside the stencil;
//! - [`fingerprint`]: FNV-1a over 64-bit words, the solver tests' bit fingerprints;
//! - [`headers`]: the FMI layers' C-header checks against fmpy's standard headers;
//! - [`structure`]: the outputs' declared dependencies, read from the XML text;
//! - [`valve_runs`] (feature `valve`): the servovalve runs of the model's and the bench's
//!   tests (blocked ports, held inputs, direct-current drive at its null).
//!
//! Unsafe code is forbidden except in [`alloc`]: a `GlobalAlloc` implementation is an
//! `unsafe impl` by definition; that module forwards every call to `System` unchanged.

#![deny(unsafe_code)]

#[allow(unsafe_code)]
pub mod alloc;
pub mod diff;
pub mod fingerprint;
pub mod headers;
pub mod rng;
pub mod structure;
#[cfg(feature = "valve")]
pub mod valve_runs;
