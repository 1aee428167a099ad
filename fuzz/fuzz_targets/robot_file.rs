//! `Robot::from_toml_str` on arbitrary text (bytes read as lossy UTF-8) never panics, and a
//! robot it reads writes back (`to_toml_string`) to text that reads back to an equal robot.
//! The same bytes also decode to a robot built through the constructors (fuzzed names,
//! offsets, tension limits, cable materials, platform, radius, tolerance, home, workspace)
//! whose file must round-trip too.

#![no_main]

use arbitrary::Unstructured;
use dscr::{Cable, CableMaterial, Platform, Robot, TensionLimits};
use libfuzzer_sys::fuzz_target;

fn round_trip(robot: &Robot, origin: &str) {
    let written = robot.to_toml_string();
    let again = Robot::from_toml_str(&written).unwrap_or_else(|e| {
        panic!("{origin}: the written robot file does not read back: {e}\n--- written:\n{written}")
    });
    assert_eq!(
        robot, &again,
        "{origin}: the robot read back differs\n--- written:\n{written}"
    );
    assert_eq!(
        written,
        again.to_toml_string(),
        "{origin}: writing the read-back robot gives other text"
    );
}

/// A string from the input: often short and printable, sometimes anything.
fn text(u: &mut Unstructured) -> String {
    let len = usize::from(u.arbitrary::<u8>().unwrap_or(0) % 24);
    let bytes = u.bytes(len.min(u.len())).unwrap_or_default();
    String::from_utf8_lossy(bytes).into_owned()
}

fn constructed(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Some(robot) = dscr_fuzz::robot(&mut u) else {
        return;
    };
    let name = text(&mut u);
    let cables: Vec<Cable> = robot
        .cables()
        .iter()
        .map(|c| {
            let mut cable = if u.arbitrary::<bool>().unwrap_or(false) {
                c.clone().with_name(text(&mut u))
            } else {
                c.clone()
            };
            // Whatever the constructors accept of fuzzed limits and materials.
            if let Ok(limits) = TensionLimits::new(dscr_fuzz::num(&mut u), dscr_fuzz::num(&mut u)) {
                cable = cable.with_tension_limits(limits);
            }
            let mut material = CableMaterial::default();
            if let Ok(m) = material.with_ea(dscr_fuzz::num(&mut u)) {
                material = m;
            }
            let weight = dscr_fuzz::num(&mut u);
            let weighed = if u.arbitrary::<bool>().unwrap_or(false) {
                material.with_weight(weight)
            } else {
                material.with_mass_per_length(weight)
            };
            cable.with_material(weighed.unwrap_or(material))
        })
        .collect();
    let Ok(mut named) = Robot::new(name, cables) else {
        panic!("renaming a valid robot's cables made it invalid");
    };
    if let Ok(platform) = Platform::new(dscr_fuzz::num(&mut u)) {
        named = named.with_platform(
            platform
                .with_gravity(dscr_fuzz::num(&mut u))
                .unwrap_or(platform),
        );
    }
    if let Some(r) = robot.anchor_radius() {
        named = named
            .with_anchor_radius(r)
            .expect("radius of a valid robot");
    }
    if let Some(t) = robot.length_tolerance() {
        named = named
            .with_length_tolerance(t)
            .expect("tolerance of a valid robot");
    }
    if let Some(h) = robot.home() {
        named = named
            .with_home(h.position.into(), h.cable_lengths.clone())
            .expect("home of a valid robot");
    }
    if let Some(w) = robot.workspace() {
        named = named
            .with_workspace(*w)
            .expect("workspace of a valid robot");
    }
    round_trip(&named, "constructed robot");
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(robot) = Robot::from_toml_str(&text) {
        round_trip(&robot, "parsed robot");
    }
    constructed(data);
});
