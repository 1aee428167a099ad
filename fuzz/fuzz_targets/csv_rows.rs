//! `dscr_cli::csv_table::process_streams` on arbitrary bytes as the CSV, with the `fk` row
//! closure (nonlinear forward kinematics on the built-in ARAS-CAM, x, y, z formatted by
//! `dscr_cli::number::format`): errors are fine, panics are not. Each formatted coordinate must
//! read back (`number::parse`) to the same f64.
//!
//! Bad rows are reported on stderr; run with `-- -close_fd_mask=2` to silence them.

#![no_main]

use std::sync::OnceLock;

use dscr::fk::{ForwardKinematics, Nonlinear};
use dscr_cli::{csv_table, number};
use libfuzzer_sys::fuzz_target;

fn solver() -> &'static Nonlinear {
    static SOLVER: OnceLock<Nonlinear> = OnceLock::new();
    SOLVER.get_or_init(|| Nonlinear::new(&dscr::robots::aras_cam()).expect("built-in robot"))
}

fuzz_target!(|data: &[u8]| {
    let solver = solver();
    let needed: Vec<String> = ["l1", "l2", "l3", "l4"].map(String::from).to_vec();
    let added = ["x", "y", "z"];
    let _ = csv_table::process_streams(
        "fuzz input",
        data,
        std::io::sink(),
        &needed,
        |_| Ok(needed.clone()),
        &added,
        |readings| {
            assert_eq!(readings.len(), 4, "the row closure got {readings:?}");
            let s = solver.solve(readings).map_err(|e| e.to_string())?;
            // Finding F1 (fuzz/README.md, fixed): a reading whose square overflowed gave Ok
            // with a NaN position.
            assert!(
                s.position.iter().all(|c| c.is_finite()),
                "nonlinear returned Ok with a non-finite position {:?} for {readings:?}",
                s.position
            );
            let cells: Vec<String> = s.position.iter().map(|&c| number::format(c)).collect();
            for (cell, &c) in cells.iter().zip(s.position.iter()) {
                let back = number::parse("x", cell).expect("a formatted number parses");
                assert!(
                    back.to_bits() == c.to_bits() || (c.is_nan() && back.is_nan()),
                    "{c:?} formats as {cell:?}, which reads back as {back:?}"
                );
            }
            Ok(cells)
        },
    );
});
