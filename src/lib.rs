pub use rwiv_core::*;
