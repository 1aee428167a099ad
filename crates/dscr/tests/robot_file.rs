//! The robot file: a full example read value by value, random robots written and read back bit
//! for bit, and every validation error with its message and place.

mod common;

use dscr::{Cable, CableMaterial, Error, LineWeight, Platform, Robot, TensionLimits, Workspace};
use nalgebra::Vector3;
use proptest::prelude::*;

/// Line and column (from 1, in characters) of the first `needle` in `text`, counted here.
fn place(text: &str, needle: &str) -> (usize, usize) {
    let offset = text
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` not in the text"));
    let mut line = 1;
    let mut column = 1;
    for ch in text[..offset].chars() {
        if ch == '\n' {
            line += 1;
            column = 1;
        } else {
            column += 1;
        }
    }
    (line, column)
}

/// The message, line and column of a robot-file error, or a panic naming what came instead.
fn file_error(text: &str) -> (String, usize, usize) {
    match Robot::from_toml_str(text) {
        Err(Error::RobotFile {
            line,
            column,
            source,
        }) => (source.to_string(), line, column),
        other => panic!("expected a robot-file error for\n{text}\ngot {other:?}"),
    }
}

const FULL: &str = r#"# The ARAS-CAM robot file, every key used.
name = "ARAS-CAM"

[[cables]]                  # cable i uses the i-th [[cables]] table
anchor = [-4.0, -3.0, 0.0]  # metres
length_offset = 0.0         # optional: encoder reading minus true length (m)
name = "south-west"         # optional label

[[cables]]
anchor = [-4.0, 3.0, 0.0]
length_offset = 0.125
name = "north-west"

[[cables]]
anchor = [4.0, 3.0, 0.0]
name = "north-east"

[[cables]]
anchor = [4.0, -3.0, 0.0]
length_offset = -0.002

[uncertainty]               # optional
anchor_radius = 0.25        # each true anchor lies within this distance of its nominal one (m)
length_tolerance = 0.01     # how far readings may disagree beyond that (m)

[home]                      # optional
position = [0.0, 0.0, -2.0]
lengths = [5.385, 5.510, 5.385, 5.383]   # readings at home, one per cable (m)

[workspace]                 # optional box (m)
min = [-3.5, -2.5, -3.5]
max = [3.5, 2.5, -0.3]
"#;

#[test]
fn the_full_example_reads_value_by_value() {
    let robot = Robot::from_toml_str(FULL).unwrap();
    assert_eq!(robot.name(), "ARAS-CAM");
    let expected = [
        ([-4.0, -3.0, 0.0], 0.0, Some("south-west")),
        ([-4.0, 3.0, 0.0], 0.125, Some("north-west")),
        ([4.0, 3.0, 0.0], 0.0, Some("north-east")),
        ([4.0, -3.0, 0.0], -0.002, None),
    ];
    assert_eq!(robot.cable_count(), 4);
    for (cable, (anchor, offset, name)) in robot.cables().iter().zip(expected) {
        assert_eq!(cable.anchor, Vector3::from(anchor));
        assert_eq!(cable.length_offset, offset);
        assert_eq!(cable.name.as_deref(), name);
    }
    assert_eq!(robot.anchor_radius(), Some(0.25));
    assert_eq!(robot.length_tolerance(), Some(0.01));
    let home = robot.home().unwrap();
    assert_eq!(home.position, Vector3::new(0.0, 0.0, -2.0));
    assert_eq!(home.cable_lengths, [5.385, 5.510, 5.385, 5.383]);
    // The home readings are sqrt(29) m plus each offset, to the 1 mm they are written with.
    let readings = robot.inverse_kinematics(&home.position).unwrap();
    for (reading, written) in readings.iter().zip(&home.cable_lengths) {
        assert!((reading - written).abs() < 1e-3, "{reading} vs {written}");
    }
    let workspace = robot.workspace().unwrap();
    assert_eq!(workspace.min, Vector3::new(-3.5, -2.5, -3.5));
    assert_eq!(workspace.max, Vector3::new(3.5, 2.5, -0.3));
    // Apart from the names, offsets, tolerance and home, this is the built-in robot.
    let bare = Robot::from_anchors("ARAS-CAM", &expected.map(|e| e.0))
        .unwrap()
        .with_anchor_radius(0.25)
        .unwrap()
        .with_workspace(*workspace)
        .unwrap();
    assert_eq!(bare, dscr::robots::aras_cam());
}

#[test]
fn only_the_cables_are_required() {
    let text = "[[cables]]\nanchor = [0.0, 0.0, 2.0]\n[[cables]]\nanchor = [2.0, 0.0, 2.0]\n[[cables]]\nanchor = [1.0, 2.0, 2.0]\n";
    let robot = Robot::from_toml_str(text).unwrap();
    let expected =
        Robot::from_anchors("", &[[0.0, 0.0, 2.0], [2.0, 0.0, 2.0], [1.0, 2.0, 2.0]]).unwrap();
    assert_eq!(robot, expected);
    assert_eq!(robot.anchor_radius(), None);
    assert_eq!(robot.home(), None);
    assert_eq!(robot.workspace(), None);
}

/// Every float of a robot, as bits.
fn float_bits(robot: &Robot) -> Vec<u64> {
    let mut bits = Vec::new();
    for c in robot.cables() {
        bits.extend(c.anchor.iter().map(|v| v.to_bits()));
        bits.push(c.length_offset.to_bits());
        bits.push(c.tension_limits.min().to_bits());
        bits.push(c.tension_limits.max().to_bits());
        bits.extend(c.material.ea().map(f64::to_bits));
        bits.extend(c.material.line_weight().map(|w| match w {
            LineWeight::PerMetre(v) => v.to_bits(),
            LineWeight::MassPerMetre(v) => !v.to_bits(),
        }));
    }
    if let Some(p) = robot.platform() {
        bits.push(p.mass().to_bits());
        bits.push(p.gravity().to_bits());
    }
    bits.extend(robot.anchor_radius().map(f64::to_bits));
    bits.extend(robot.length_tolerance().map(f64::to_bits));
    if let Some(h) = robot.home() {
        bits.extend(h.position.iter().map(|v| v.to_bits()));
        bits.extend(h.cable_lengths.iter().map(|v| v.to_bits()));
    }
    if let Some(w) = robot.workspace() {
        bits.extend(w.min.iter().chain(w.max.iter()).map(|v| v.to_bits()));
    }
    bits
}

/// Any finite float: zeros of both signs, subnormals, and the extremes included.
fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
        Just(-0.0),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        -1e3f64..1e3,
    ]
}

/// Any finite float a position may have: within `MAX_MAGNITUDE`, the limit itself included.
fn in_range() -> impl Strategy<Value = f64> {
    finite().prop_map(|v| v.clamp(-dscr::MAX_MAGNITUDE, dscr::MAX_MAGNITUDE))
}

/// Any length setting (radius, tolerance): finite, >= 0 (-0.0 included), within
/// `MAX_MAGNITUDE`.
fn length_setting() -> impl Strategy<Value = f64> {
    non_negative().prop_map(|v| v.min(dscr::MAX_MAGNITUDE))
}

/// Any finite float >= 0, -0.0 included.
fn non_negative() -> impl Strategy<Value = f64> {
    prop_oneof![finite().prop_map(f64::abs), Just(-0.0)]
}

/// Any finite float > 0.
fn positive() -> impl Strategy<Value = f64> {
    finite()
        .prop_map(f64::abs)
        .prop_filter("positive", |v| *v > 0.0)
}

/// A cable's tension limits and material: the defaults, or any valid values (a maximum of
/// infinity, a minimum of -0.0, the limits equal, weights by either key).
fn physics() -> impl Strategy<Value = (TensionLimits, CableMaterial)> {
    let limits = prop_oneof![
        Just(TensionLimits::DEFAULT),
        (non_negative(), non_negative(), any::<bool>()).prop_map(|(a, b, unlimited)| {
            let (min, max) = if a <= b { (a, b) } else { (b, a) };
            TensionLimits::new(min, if unlimited { f64::INFINITY } else { max }).unwrap()
        }),
    ];
    let material = (
        proptest::option::of(positive()),
        proptest::option::of((non_negative(), any::<bool>())),
    )
        .prop_map(|(ea, weight)| {
            let mut m = CableMaterial::default();
            if let Some(ea) = ea {
                m = m.with_ea(ea).unwrap();
            }
            match weight {
                Some((w, true)) => m.with_weight(w).unwrap(),
                Some((w, false)) => m.with_mass_per_length(w).unwrap(),
                None => m,
            }
        });
    (limits, material)
}

fn label() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<String>(),
        Just(String::new()),
        Just("quote \" backslash \\ newline \n tab \t nul \u{0} del \u{7f}".to_owned()),
        Just("'''\"\"\" [[cables]] # not a comment".to_owned()),
    ]
}

fn random_robot() -> impl Strategy<Value = Robot> {
    common::layout().prop_flat_map(|layout| {
        let n = layout.anchors.len();
        (
            Just(layout),
            label(),
            proptest::collection::vec((finite(), proptest::option::of(label()), physics()), n),
            proptest::option::of((non_negative(), proptest::option::of(positive()))),
            proptest::option::of(length_setting()),
            proptest::option::of(length_setting()),
            proptest::option::of((
                proptest::array::uniform3(in_range()),
                proptest::collection::vec(non_negative(), n),
            )),
            proptest::option::of((
                proptest::array::uniform3(-1e3f64..1e3),
                proptest::array::uniform3(1e-9f64..1e3),
            )),
        )
            .prop_map(
                |(layout, name, cables, platform, radius, tolerance, home, workspace)| {
                    let cables = layout
                        .anchors
                        .iter()
                        .zip(cables)
                        .map(|(&a, (offset, label, (limits, material)))| {
                            let c = Cable::new(a)
                                .with_length_offset(offset)
                                .with_tension_limits(limits)
                                .with_material(material);
                            match label {
                                Some(l) => c.with_name(l),
                                None => c,
                            }
                        })
                        .collect();
                    let mut robot = Robot::new(name, cables).unwrap();
                    if let Some((mass, gravity)) = platform {
                        let mut p = Platform::new(mass).unwrap();
                        if let Some(g) = gravity {
                            p = p.with_gravity(g).unwrap();
                        }
                        robot = robot.with_platform(p);
                    }
                    if let Some(r) = radius {
                        robot = robot.with_anchor_radius(r).unwrap();
                    }
                    if let Some(t) = tolerance {
                        robot = robot.with_length_tolerance(t).unwrap();
                    }
                    // A home pose's readings must fit its position: those of inverse kinematics,
                    // when they are finite.
                    if let Some((position, _)) = home
                        && let Ok(lengths) = robot.inverse_kinematics(&Vector3::from(position))
                        && let Ok(with_home) = robot.clone().with_home(position, lengths)
                    {
                        robot = with_home;
                    }
                    // A box above the highest anchor is refused; this test is about the text.
                    if let Some((min, size)) = workspace {
                        let max = [0, 1, 2].map(|k| min[k] + size[k]);
                        if let Ok(with_box) = robot
                            .clone()
                            .with_workspace(Workspace::new(min, max).unwrap())
                        {
                            robot = with_box;
                        }
                    }
                    robot
                },
            )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn writing_and_reading_back_gives_the_same_robot(robot in random_robot()) {
        let text = robot.to_toml_string();
        let back = Robot::from_toml_str(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(&back, &robot, "{}", text);
        prop_assert_eq!(float_bits(&back), float_bits(&robot), "{}", text);
        // And the text is stable: writing the robot read back gives the same text.
        prop_assert_eq!(back.to_toml_string(), text);
    }
}

#[test]
fn the_built_in_robots_round_trip() {
    for robot in [
        dscr::robots::aras_cam(),
        dscr::robots::stadium(),
        dscr::robots::tripod(),
    ] {
        let back = Robot::from_toml_str(&robot.to_toml_string()).unwrap();
        assert_eq!(back, robot);
        assert_eq!(float_bits(&back), float_bits(&robot));
    }
}

/// Three valid cables, each anchor on its own line.
const TRIPOD: &str = "name = \"tripod\"\n[[cables]]\nanchor = [0.0, 0.0, 2.0]\n[[cables]]\nanchor = [2.0, 0.0, 2.0]\n[[cables]]\nanchor = [1.0, 2.0, 2.0]\n";

#[test]
fn the_tripod_text_is_valid() {
    assert_eq!(Robot::from_toml_str(TRIPOD).unwrap().cable_count(), 3);
}

#[test]
fn fewer_than_three_cables() {
    let two = TRIPOD.replace("[[cables]]\nanchor = [1.0, 2.0, 2.0]\n", "");
    for (text, count) in [("name = \"empty\"\n", 0), ("", 0), (two.as_str(), 2)] {
        let error = Robot::from_toml_str(text).unwrap_err();
        assert_eq!(error, Error::TooFewCables { count }, "{text}");
        assert_eq!(
            error.to_string(),
            format!("a robot needs at least 3 cables, found {count}")
        );
    }
}

#[test]
fn an_anchor_needs_three_coordinates() {
    for (bad, count) in [("[2.0, 0.0]", 2), ("[2.0, 0.0, 2.0, 1.0]", 4), ("[]", 0)] {
        let text = TRIPOD.replace("[2.0, 0.0, 2.0]", bad);
        let (message, line, column) = file_error(&text);
        assert_eq!((line, column), place(&text, bad), "{text}");
        assert_eq!((line, column), (5, 10));
        assert_eq!(
            message,
            format!(
                "cables[1].anchor (cable 2) has {count} coordinates; expected three, [x, y, z] in metres"
            )
        );
    }
}

/// The place of a fault of cable `cable` (from 1) lies in its table: from its `[[cables]]`
/// header to the line of `key`.
fn assert_in_cable_table(text: &str, cable: usize, key_line: usize, line: usize) {
    let header = text
        .lines()
        .enumerate()
        .filter(|(_, l)| l.starts_with("[[cables]]"))
        .nth(cable - 1)
        .map(|(k, _)| k + 1)
        .unwrap();
    assert!(
        (header..=key_line).contains(&line),
        "line {line} is not in cable {cable}'s table (lines {header} to {key_line}):\n{text}"
    );
}

#[test]
fn a_non_finite_anchor_names_its_cable() {
    for (bad, shown) in [
        ("nan", "NaN"),
        ("+inf", "inf"),
        ("-inf", "-inf"),
        ("-nan", "NaN"),
    ] {
        let text = TRIPOD.replace("[2.0, 0.0, 2.0]", &format!("[2.0, {bad}, 2.0]"));
        let (message, line, _) = file_error(&text);
        assert_eq!(
            message,
            format!("cable 2: anchor [2.0, {shown}, 2.0] is not finite"),
            "{text}"
        );
        assert_in_cable_table(&text, 2, 5, line);
    }
}

#[test]
fn a_non_finite_length_offset_names_its_cable() {
    let text = TRIPOD.replace(
        "[1.0, 2.0, 2.0]\n",
        "[1.0, 2.0, 2.0]\nlength_offset = inf\n",
    );
    let (message, line, _) = file_error(&text);
    assert_eq!(message, "cable 3: length_offset inf is not finite");
    assert_in_cable_table(&text, 3, 8, line);
}

#[test]
fn duplicate_anchors_name_both_cables() {
    let text = TRIPOD.replace("[1.0, 2.0, 2.0]", "[0.0, 0.0, 2.0]");
    let (message, line, _) = file_error(&text);
    assert_eq!(
        message,
        "cables 1 and 3 have the same anchor [0.0, 0.0, 2.0]; every cable needs its own anchor"
    );
    assert_in_cable_table(&text, 3, 7, line);
}

#[test]
fn collinear_anchors() {
    let text = TRIPOD.replace("[1.0, 2.0, 2.0]", "[5.0, 0.0, 2.0]");
    let error = Robot::from_toml_str(&text).unwrap_err();
    assert_eq!(error, Error::CollinearAnchors { count: 3 });
    assert_eq!(
        error.to_string(),
        "all 3 anchors lie on one straight line; no position can be found from such a robot"
    );
}

#[test]
fn invalid_uncertainty_settings() {
    for (key, value, shown) in [
        ("anchor_radius", "-0.25", "-0.25"),
        ("anchor_radius", "nan", "NaN"),
        ("anchor_radius", "inf", "inf"),
        ("length_tolerance", "-1e-3", "-0.001"),
    ] {
        let text = format!("{TRIPOD}\n[uncertainty]\n{key} = {value}\n");
        let (message, line, column) = file_error(&text);
        assert_eq!(
            message,
            format!("uncertainty.{key} = {shown} must be a finite number >= 0 (metres)")
        );
        assert_eq!((line, column), (10, key.len() + 4), "{text}");
    }
}

#[test]
fn home_needs_one_length_per_cable() {
    for lengths in ["[5.0, 5.0]", "[5.0, 5.0, 5.0, 5.0]", "[]"] {
        let text = format!("{TRIPOD}[home]\nposition = [1.0, 1.0, 0.0]\nlengths = {lengths}\n");
        let (message, line, column) = file_error(&text);
        let found = lengths.matches("5.0").count();
        assert_eq!(
            message,
            format!("home.lengths has {found} values but the robot has 3 cables")
        );
        assert_eq!((line, column), (10, 11), "{text}");
    }
}

#[test]
fn home_values_must_be_valid() {
    let text = format!("{TRIPOD}[home]\nposition = [1.0, 1.0]\nlengths = [5.0, 5.0, 5.0]\n");
    let (message, line, column) = file_error(&text);
    assert_eq!(
        message,
        "home.position has 2 coordinates; expected three, [x, y, z] in metres"
    );
    assert_eq!((line, column), (9, 12));

    let text = format!("{TRIPOD}[home]\nposition = [1.0, nan, 0.0]\nlengths = [5.0, 5.0, 5.0]\n");
    let (message, line, _) = file_error(&text);
    assert_eq!(message, "home.position [1.0, NaN, 0.0] is not finite");
    assert_eq!(line, 9);

    let text = format!("{TRIPOD}[home]\nposition = [1.0, 1.0, 0.0]\nlengths = [5.0, -5.0, 5.0]\n");
    let (message, line, _) = file_error(&text);
    // Regression: the index used to be the cable number, so `home.lengths[2]` named the
    // third value while `cables[1]` names the second table.
    assert_eq!(
        message,
        "home.lengths[1] (cable 2) = -5 must be a finite length >= 0 (metres)"
    );
    assert_eq!(line, 10);
}

#[test]
fn unknown_keys_are_errors_where_they_stand() {
    let cases = [
        (
            format!("colour = \"red\"\n{TRIPOD}"),
            "colour",
            "expected one of `name`, `cables`, `platform`, `uncertainty`, `home`, `workspace`",
        ),
        (
            TRIPOD.replace("anchor = [2.0", "anchr = [2.0"),
            "anchr",
            "expected one of `anchor`, `length_offset`, `name`, `min_tension`, `max_tension`, `ea`, `weight`, `mass_per_length`, `pulley`, `spool`",
        ),
        (
            TRIPOD.replace(
                "anchor = [1.0, 2.0, 2.0]",
                "anchor = [1.0, 2.0, 2.0]\noffset = 0.1",
            ),
            "offset",
            "expected one of `anchor`, `length_offset`, `name`, `min_tension`, `max_tension`, `ea`, `weight`, `mass_per_length`, `pulley`, `spool`",
        ),
        (
            format!("{TRIPOD}[uncertainty]\nanchor_radius = 0.1\nradius = 0.2\n"),
            "radius =",
            "expected `anchor_radius` or `length_tolerance`",
        ),
        (
            format!(
                "{TRIPOD}[home]\nposition = [1.0, 1.0, 0.0]\nlengths = [5.0, 5.0, 5.0]\nreadings = []\n"
            ),
            "readings",
            "expected `position` or `lengths`",
        ),
        (
            format!(
                "{TRIPOD}[workspace]\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]\nmid = [0.5, 0.5, 0.5]\n"
            ),
            "mid",
            "expected `min` or `max`",
        ),
        (
            format!("{TRIPOD}[limits]\nspeed = 1.0\n"),
            "[limits]",
            "expected one of `name`, `cables`, `platform`, `uncertainty`, `home`, `workspace`",
        ),
    ];
    for (text, key, expected) in cases {
        let (message, line, column) = file_error(&text);
        let name = key.trim_end_matches(" =").trim_matches(['[', ']']);
        assert_eq!(
            message,
            format!("unknown field `{name}`, {expected}"),
            "{text}"
        );
        let at_line_start = if text.starts_with(key) {
            0
        } else {
            text.find(&format!("\n{key}")).unwrap() + 1
        };
        assert_eq!(line, text[..at_line_start].matches('\n').count() + 1);
        // The key itself: column 1, or 2 for a table name after its `[`.
        assert_eq!(
            column,
            text[at_line_start..].find(name).unwrap() + 1,
            "{text}"
        );
    }
}

/// The place toml itself reports in its own message ("TOML parse error at line L, column C").
fn toml_place(text: &str) -> (usize, usize) {
    let shown = toml::from_str::<toml::Table>(text).unwrap_err().to_string();
    let numbers: Vec<usize> = shown
        .lines()
        .next()
        .unwrap()
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect();
    (numbers[0], numbers[1])
}

#[test]
fn syntax_errors_give_line_and_column() {
    let cases = [
        // An unterminated array runs on to the next line, where `[` is neither `,` nor `]` ...
        (TRIPOD.replace("[2.0, 0.0, 2.0]", "[2.0, 0.0, 2.0"), (6, 1)),
        // ... a value with no key, two values for one key (toml marks the whole malformed value
        // `0.1 0.2`), a broken table header.
        (TRIPOD.replace("anchor = [2.0", "= [2.0"), (5, 1)),
        (
            format!("{TRIPOD}[uncertainty]\nanchor_radius = 0.1 0.2\n"),
            (9, 17),
        ),
        (
            TRIPOD.replace("[[cables]]\nanchor = [1.0", "[[cables]\nanchor = [1.0"),
            (6, 10),
        ),
        // Columns count characters, not bytes.
        (
            TRIPOD.replace("name = \"tripod\"", "name = \"Zürich ☃\" !"),
            (1, 19),
        ),
    ];
    for (text, expected) in cases {
        let (message, line, column) = file_error(&text);
        assert!(!message.is_empty());
        assert!(
            !message.contains("TOML parse error"),
            "the place is not repeated: {message}"
        );
        assert_eq!(
            (line, column),
            toml_place(&text),
            "toml's own place for\n{text}\n{message}"
        );
        assert_eq!((line, column), expected, "{text}\n{message}");
    }
    let (message, ..) = file_error("name = \"unterminated\n");
    assert!(message.contains("string"), "{message}");
}

#[test]
fn values_of_the_wrong_kind() {
    let cases = [
        (
            format!("{TRIPOD}[uncertainty]\nanchor_radius = \"big\"\n"),
            "\"big\"",
            "invalid type: string \"big\", expected f64",
        ),
        (
            TRIPOD.replace("[2.0, 0.0, 2.0]", "\"2, 0, 2\""),
            "\"2, 0, 2\"",
            "invalid type: string \"2, 0, 2\", expected a sequence",
        ),
        (
            TRIPOD.replace("name = \"tripod\"", "name = 7"),
            "7",
            "invalid type: integer `7`, expected a string",
        ),
        (
            TRIPOD.replace("[2.0, 0.0, 2.0]", "[2.0, \"0\", 2.0]"),
            "\"0\"",
            "invalid type: string \"0\", expected f64",
        ),
    ];
    for (text, value, expected) in cases {
        let (message, line, column) = file_error(&text);
        assert_eq!(message, expected, "{text}");
        assert_eq!((line, column), place(&text, value), "{text}");
    }
}

#[test]
fn integers_are_accepted_as_metres() {
    let text = TRIPOD.replace("[2.0, 0.0, 2.0]", "[2, 0, 2]");
    let robot = Robot::from_toml_str(&text).unwrap();
    assert_eq!(robot.cables()[1].anchor, Vector3::new(2.0, 0.0, 2.0));
}

#[test]
fn an_empty_workspace_names_the_axis() {
    for (min, max, axis) in [
        ("[0.0, 0.0, -1.0]", "[1.0, 1.0, -1.0]", "z"),
        ("[2.0, 0.0, -1.0]", "[1.0, 1.0, 0.0]", "x"),
        ("[0.0, 1.0, -1.0]", "[1.0, 0.5, 0.0]", "y"),
    ] {
        let text = format!("{TRIPOD}[workspace]\nmin = {min}\nmax = {max}\n");
        let (message, line, _) = file_error(&text);
        assert_eq!(
            message,
            format!(
                "workspace.min {min} must be below workspace.max {max} in every coordinate (axis {axis})"
            )
        );
        assert!(
            (8..=10).contains(&line),
            "line {line} is not in [workspace]:\n{text}"
        );
    }
    let text = format!("{TRIPOD}[workspace]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0, 1.0]\n");
    let (message, line, column) = file_error(&text);
    assert_eq!(
        message,
        "workspace.min has 2 coordinates; expected three, [x, y, z] in metres"
    );
    assert_eq!((line, column), (9, 7));
}

/// A robot-file error says where; what is wrong there is its source, kept as the error it is
/// (TOML's, a coordinate count, or the model's check), not as a message.
#[test]
fn a_robot_file_error_keeps_what_is_wrong_as_its_source() {
    use dscr::RobotFileError;
    let source = |text: &str| match Robot::from_toml_str(text) {
        Err(Error::RobotFile { source, .. }) => *source,
        other => panic!("expected a robot-file error, got {other:?}"),
    };
    assert!(matches!(source("name\n"), RobotFileError::Toml(_)));
    let two = TRIPOD.replace("[1.0, 2.0, 2.0]", "[1.0, 2.0]");
    assert_eq!(
        source(&two),
        RobotFileError::CoordinateCount {
            key: "cables[2].anchor (cable 3)".to_owned(),
            found: 2
        }
    );
    let negative = format!("{TRIPOD}[uncertainty]\nanchor_radius = -1.0\n");
    assert!(matches!(
        source(&negative),
        RobotFileError::Invalid(e) if matches!(*e, Error::InvalidSetting { key: "uncertainty.anchor_radius", .. })
    ));
    let error = Robot::from_toml_str(&two).unwrap_err();
    let problem = std::error::Error::source(&error).map(ToString::to_string);
    assert_eq!(
        problem.as_deref(),
        Some("cables[2].anchor (cable 3) has 2 coordinates; expected three, [x, y, z] in metres")
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Pulleys (on some cables, any axis) and spools (on every cable or none) are written and
    /// read back to an equal robot, bit for bit, with the same text.
    #[test]
    fn a_robot_with_pulleys_and_spools_round_trips((robot, _) in common::winch_robot()) {
        let text = robot.to_toml_string();
        let back = Robot::from_toml_str(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(&back, &robot, "{}", text);
        prop_assert!(text.contains("[cables.pulley]"), "{}", text);
        prop_assert_eq!(text.contains("[cables.spool]"), robot.has_spools(), "{}", text);
        prop_assert_eq!(back.to_toml_string(), text);
    }
}

/// The statics' keys, every one given: the `[platform]` table and each cable's tension limits
/// and material.
const PHYSICS: &str = r#"name = "camera"

[[cables]]
anchor = [0.0, 0.0, 2.0]
min_tension = 5.0
max_tension = 400.0
ea = 2e5
mass_per_length = 0.015

[[cables]]
anchor = [2.0, 0.0, 2.0]
weight = 0.15

[[cables]]
anchor = [1.0, 2.0, 2.0]
max_tension = 250

[platform]
mass = 2.0
gravity = 9.80665
"#;

#[test]
fn the_platform_and_the_cable_physics_read_value_by_value() {
    let robot = Robot::from_toml_str(PHYSICS).unwrap();
    let platform = robot.platform().unwrap();
    assert_eq!((platform.mass(), platform.gravity()), (2.0, 9.80665));
    assert_eq!(robot.gravity(), 9.80665);
    let [first, second, third] = robot.cables() else {
        panic!("three cables")
    };
    assert_eq!(
        (first.tension_limits.min(), first.tension_limits.max()),
        (5.0, 400.0)
    );
    assert_eq!(first.material.ea(), Some(2e5));
    assert_eq!(
        first.material.line_weight(),
        Some(LineWeight::MassPerMetre(0.015))
    );
    assert_eq!(
        first.material.weight_per_metre(robot.gravity()),
        0.015 * 9.80665
    );
    // A cable without keys has the defaults: 1 N to no limit, inextensible and weightless.
    assert_eq!(second.tension_limits, TensionLimits::DEFAULT);
    assert_eq!(
        (TensionLimits::DEFAULT.min(), TensionLimits::DEFAULT.max()),
        (1.0, f64::INFINITY)
    );
    assert_eq!(second.material.ea(), None);
    assert_eq!(second.material.weight_per_metre(9.81), 0.15);
    assert_eq!(third.tension_limits.max(), 250.0);
    assert_eq!(third.material, CableMaterial::default());
    assert!(third.material.is_ideal());
    // Written back: the keys as given, the defaults left out, and the same robot read back.
    let text = robot.to_toml_string();
    for key in [
        "min_tension = 5.0",
        "max_tension = 400.0",
        "ea = 200000.0",
        "mass_per_length = 0.015",
        "weight = 0.15",
        "[platform]",
        "mass = 2.0",
        "gravity = 9.80665",
    ] {
        assert!(text.contains(key), "{key} not in\n{text}");
    }
    assert_eq!(text.matches("min_tension").count(), 1, "{text}");
    assert_eq!(Robot::from_toml_str(&text).unwrap(), robot);
    // Without [platform] a robot has no mass and the standard gravity.
    let bare = Robot::from_toml_str(TRIPOD).unwrap();
    assert_eq!((bare.platform(), bare.gravity()), (None, 9.81));
    let text = PHYSICS.replace("gravity = 9.80665\n", "");
    assert_eq!(Robot::from_toml_str(&text).unwrap().gravity(), 9.81);
    assert!(
        !Robot::from_toml_str(&text)
            .unwrap()
            .to_toml_string()
            .contains("gravity")
    );
}

#[test]
fn bad_physics_name_the_cable_the_key_and_the_line() {
    let cases = [
        (
            "min_tension = 5.0",
            "min_tension = -1.0",
            "cable 1: min_tension = -1 must be a finite number >= 0 (N)",
        ),
        (
            "min_tension = 5.0",
            "min_tension = nan",
            "cable 1: min_tension = NaN must be a finite number >= 0 (N)",
        ),
        (
            "min_tension = 5.0",
            "min_tension = inf",
            "cable 1: min_tension = inf must be a finite number >= 0 (N)",
        ),
        (
            "max_tension = 400.0",
            "max_tension = -400.0",
            "cable 1: max_tension = -400 must be at least 0 (N)",
        ),
        (
            "max_tension = 400.0",
            "max_tension = 4.0",
            "cable 1: min_tension = 5 N is above max_tension = 4 N",
        ),
        (
            "max_tension = 250",
            "max_tension = 0.5",
            "cable 3: min_tension = 1 N is above max_tension = 0.5 N",
        ),
        (
            "ea = 2e5",
            "ea = 0.0",
            "cable 1: ea = 0 must be a finite number > 0 (N)",
        ),
        (
            "ea = 2e5",
            "ea = -2e5",
            "cable 1: ea = -200000 must be a finite number > 0 (N)",
        ),
        (
            "ea = 2e5",
            "ea = inf",
            "cable 1: ea = inf must be a finite number > 0 (N)",
        ),
        (
            "mass_per_length = 0.015",
            "mass_per_length = -0.015",
            "cable 1: mass_per_length = -0.015 must be a finite number >= 0 (kg per metre)",
        ),
        (
            "weight = 0.15",
            "weight = nan",
            "cable 2: weight = NaN must be a finite number >= 0 (N per metre)",
        ),
        (
            "weight = 0.15",
            "weight = 0.15\nmass_per_length = 0.015",
            "cable 2: give weight (N per metre) or mass_per_length (kg per metre), not both",
        ),
        (
            "mass = 2.0",
            "mass = -2.0",
            "platform.mass = -2 must be a finite number >= 0 (kg)",
        ),
        (
            "mass = 2.0",
            "mass = nan",
            "platform.mass = NaN must be a finite number >= 0 (kg)",
        ),
        (
            "gravity = 9.80665",
            "gravity = 0.0",
            "platform.gravity = 0 must be a finite number > 0 (m/s^2)",
        ),
        (
            "gravity = 9.80665",
            "gravity = -9.81",
            "platform.gravity = -9.81 must be a finite number > 0 (m/s^2)",
        ),
    ];
    for (good, bad, expected) in cases {
        assert!(PHYSICS.contains(good), "{good}");
        let text = PHYSICS.replacen(good, bad, 1);
        let (message, line, column) = file_error(&text);
        assert_eq!(message, expected, "{text}");
        // The place is the offending value: after `key = ` on its line (for two keys that
        // conflict, the second).
        let key_line = bad.lines().last().unwrap();
        let (key, _) = key_line.split_once(" = ").unwrap();
        let start = text.find(bad).unwrap() + bad.rfind(key_line).unwrap();
        let value_at = place(&text[start..], key_line);
        let before = place(&text, bad);
        let value_at = (before.0 + bad.lines().count() - 1, value_at.1);
        let at =
            if expected.contains("is above max_tension") && !bad.starts_with("max_tension = 0.5") {
                // min above max is the minimum's fault where the file gives a minimum.
                place(&text, "min_tension = 5.0")
            } else {
                value_at
            };
        assert_eq!((line, column), (at.0, at.1 + key.len() + 3), "{text}");
    }
    // A platform needs a mass; an unknown key in it is refused.
    let (message, ..) = file_error(&PHYSICS.replace("mass = 2.0\n", ""));
    assert_eq!(message, "missing field `mass`");
    let (message, ..) = file_error(&PHYSICS.replace("mass = 2.0", "mass = 2.0\nweight = 19.6"));
    assert_eq!(
        message,
        "unknown field `weight`, expected `mass` or `gravity`"
    );
}
