//! The sensitivity API at arbitrary positions (in the workspace, at or above an anchor, NaN,
//! huge) on the built-in robots and on fuzzed ones: `sensitivity`, `worst_case_error`,
//! `jacobians`, a small `sensitivity_map` and `zonotope_max_norm` never panic; an `Ok` index
//! is finite or +inf (never NaN, never negative).

#![no_main]

use arbitrary::Unstructured;
use dscr::sensitivity::{
    Norm, ParameterSet, jacobians, sensitivity, sensitivity_map, worst_case_error,
    zonotope_max_norm,
};
use dscr::testing::{BRUTE_FORCE_MAX_GENERATORS, brute_force_max_norm};
use dscr_fuzz::{fraction, num, position};
use libfuzzer_sys::fuzz_target;
use nalgebra::Vector3;

fn valid_index(value: f64) -> bool {
    value >= 0.0 && (value.is_finite() || value == f64::INFINITY)
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let robot = match u.arbitrary::<u8>().unwrap_or(0) % 8 {
        0..=2 => dscr::robots::aras_cam(),
        3 => dscr::robots::stadium(),
        4 => dscr::robots::tripod(),
        _ => match dscr_fuzz::robot(&mut u) {
            Some(r) => r,
            None => return,
        },
    };
    let n = robot.cable_count();
    let p = position(&mut u, &robot);
    if dscr_fuzz::debug() {
        eprintln!("robot:\n{}\nposition: {p:?}", robot.to_toml_string());
    }

    for set in ParameterSet::ALL {
        for norm in Norm::ALL {
            if let Ok(sigma) = sensitivity(&robot, &p, set, norm) {
                assert!(
                    valid_index(sigma),
                    "sensitivity({set}, {norm}) = {sigma} at {p:?}"
                );
            }
        }
    }

    let bounds: Vec<f64> = {
        let count = match u.arbitrary::<u8>().unwrap_or(0) % 16 {
            0 => 4 * n + 1,
            1 => 4 * n - 1,
            _ => 4 * n,
        };
        (0..count)
            .map(|_| match u.arbitrary::<u8>().unwrap_or(0) % 4 {
                0 => num(&mut u),
                _ => fraction(&mut u, 0.0, 0.1),
            })
            .collect()
    };
    let set = ParameterSet::ALL[u.choose_index(ParameterSet::ALL.len()).unwrap_or(0)];
    let norm = Norm::ALL[u.choose_index(Norm::ALL.len()).unwrap_or(0)];
    if let Ok(error) = worst_case_error(&robot, &p, set, &bounds, norm) {
        assert!(
            valid_index(error),
            "worst_case_error({set}, {norm}) = {error} at {p:?}, bounds {bounds:?}"
        );
    }

    if let Ok(j) = jacobians(&robot, &p) {
        assert_eq!(j.j.shape(), (3, 4 * n));
        assert_eq!(j.jx.shape(), (n, 3));
        assert_eq!(j.jp.shape(), (n, 4 * n));
        // Finding F4 (fuzz/README.md, fixed): when `singular` was set because the distances
        // overflowed, J had NaN (0 * inf) where the docs promise zeros.
        assert!(
            j.j.iter().all(|v| !v.is_nan()),
            "jacobians at {p:?}: J has NaN: {}",
            j.j
        );
    }

    // A small grid around the fuzzed position.
    if u.arbitrary::<u8>().unwrap_or(0) % 4 == 0 {
        let axis = |centre: f64, u: &mut Unstructured| -> Vec<f64> {
            let count = usize::from(u.arbitrary::<u8>().unwrap_or(0) % 4);
            (0..count)
                .map(|_| match u.arbitrary::<u8>().unwrap_or(0) % 4 {
                    0 => num(u),
                    _ => centre + fraction(u, -2.0, 2.0),
                })
                .collect()
        };
        let (xs, ys, heights) = (axis(p.x, &mut u), axis(p.y, &mut u), axis(p.z, &mut u));
        if let Ok(map) = sensitivity_map(&robot, set, norm, &xs, &ys, &heights, &|_| {}) {
            assert_eq!(map.values.len(), xs.len() * ys.len() * heights.len());
            for (k, &v) in map.values.iter().enumerate() {
                assert!(
                    valid_index(v),
                    "sensitivity_map({set}, {norm}) value {k} = {v}; xs {xs:?} ys {ys:?} heights {heights:?}"
                );
            }
        }
    }

    // The zonotope maximum on fuzzed generators, against brute force.
    let count =
        usize::from(u.arbitrary::<u8>().unwrap_or(0)) % (BRUTE_FORCE_MAX_GENERATORS.min(12) + 1);
    let generators: Vec<Vector3<f64>> = (0..count)
        .map(|_| match u.arbitrary::<u8>().unwrap_or(0) % 4 {
            0 => dscr_fuzz::vector(&mut u),
            _ => Vector3::from_fn(|_, _| fraction(&mut u, -1.0, 1.0)),
        })
        .collect();
    let fast = zonotope_max_norm(&generators);
    let all_finite = generators.iter().all(|g| g.iter().all(|c| c.is_finite()));
    if all_finite {
        assert!(
            valid_index(fast),
            "zonotope_max_norm = {fast} for {generators:?}"
        );
        let total: f64 = generators.iter().map(|g| g.norm()).sum();
        if let Some(slow) = brute_force_max_norm(&generators)
            && total.is_finite()
            && total < 1e150
            && total > 1e-150
        {
            assert!(
                (fast - slow).abs() <= 1e-9 * total,
                "zonotope_max_norm = {fast}, brute force = {slow} for {generators:?}"
            );
        }
    }
});
