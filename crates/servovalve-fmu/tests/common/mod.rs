//! Helpers shared by the integration tests.
pub mod importer;
pub mod standard;
