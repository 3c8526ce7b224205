//! What the end-to-end tests share: running the binary and reading its folder.

#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// The `rwiv` binary with `args`, run in `dir`.
pub fn cmd(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rwiv"));
    c.current_dir(dir).args(args);
    c
}

pub fn rwiv(dir: &Path, args: &[&str]) -> Output {
    cmd(dir, args).output().expect("run rwiv")
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Runs `args` in `dir` and checks a refusal: exit `code`, every one of
/// `needles` in the message, no panic. Returns the message.
pub fn expect_failure(dir: &Path, args: &[&str], code: i32, needles: &[&str]) -> String {
    let out = rwiv(dir, args);
    let err = text(&out.stderr);
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected `{n}` in: {err}");
    }
    err
}

/// The names in `dir`, sorted (hidden ones included).
pub fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
