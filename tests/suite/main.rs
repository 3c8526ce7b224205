//! The root package's integration tests, in one binary: one link and one
//! set of monomorphised generics instead of twenty (issue 23, finding 19).
//! Each module is one former `tests/<name>.rs`; run one with
//! `cargo test --test suite <name>::`. `tests/no_alloc.rs` stays its own
//! binary: its counting global allocator must not see the other tests.

mod bridge;
mod common;
mod damper_curve;
mod devices;
mod fe_frequencies;
mod feedback;
mod fuzz_inputs;
mod implicit;
mod integrator;
mod invalid_input;
mod linearize;
mod lqg;
mod modal_control;
mod module_order;
mod physics;
mod semiactive;
mod spectrum;
mod stability;
mod sweep_accuracy;
mod tune;
mod turbulence;
mod unit;
mod validity;
mod wind_field;
