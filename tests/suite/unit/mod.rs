//! rwiv-core's unit tests, one module per source file, through its public
//! API (they were `#[cfg(test)]` modules; issue 23, finding 19).

mod aero;
mod cable;
mod config;
mod error;
mod exact;
mod fastmath;
mod hessenberg;
mod implicit;
mod integrate_dopri5;
mod integrate_rosenbrock;
mod layout;
mod linearize;
mod optimize;
mod params;
mod rivulet;
mod sweep;
mod table;
mod taut_string;
