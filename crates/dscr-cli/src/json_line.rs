//! `track`'s JSON lines: one JSON object per sample, its readings (lengths or motor angles) in, the solution's
//! serialisation (or the error) added to it out, every other member carried as it came.

use std::collections::BTreeMap;

use dscr::fk::FkSolution;
use serde_json::Value;
use serde_json::value::RawValue;

use crate::readings::Kind;

/// A JSON sample's members, each value as its text, so that a carried value is written back
/// as it came (an integer of 30 digits stays that integer, not the nearest f64).
pub type JsonObject = BTreeMap<String, Box<RawValue>>;

/// The object of a line, empty when the line is not one.
pub fn parse(text: &str) -> JsonObject {
    serde_json::from_str(text).unwrap_or_default()
}

/// `object` with the outputs of a sample in place of any it had: the solution's
/// serialisation, or `error` with the message; as one line of JSON.
pub fn answer(
    mut object: JsonObject,
    result: &Result<FkSolution, String>,
) -> Result<String, String> {
    // The members `track` writes replace any the input has.
    for key in FkSolution::FIELDS.iter().chain(&["error"]) {
        object.remove(*key);
    }
    let members = match result {
        Ok(solution) => serde_json::to_value(solution),
        Err(message) => Ok(serde_json::json!({ "error": message })),
    };
    // JSON has no infinity: an infinite condition number is null.
    if let Ok(Value::Object(members)) = members {
        for (key, value) in members {
            // A Value always serialises.
            if let Ok(raw) = serde_json::value::to_raw_value(&value) {
                object.insert(key, raw);
            }
        }
    }
    serde_json::to_string(&object).map_err(|e| e.to_string())
}

/// The readings of a JSON sample for `robot`, with their kind: numbers `l1`..`ln` or an
/// array `lengths` of n numbers (not both), or motor angles `m1`..`mn` ([`Kind::of`]).
pub fn readings(
    text: &str,
    object: &JsonObject,
    robot: &dscr::Robot,
) -> Result<(Kind, Vec<f64>), String> {
    let cables = robot.cable_count();
    if object.is_empty() {
        return match serde_json::from_str::<Value>(text) {
            Ok(Value::Object(_)) => Err(format!(
                "the object has no readings: expected numbers l1..l{cables} or an array lengths \
                 (or motor angles m1..m{cables})"
            )),
            Ok(_) => Err("the line is not a JSON object".to_owned()),
            Err(e) => Err(format!("the line is not valid JSON: {e}")),
        };
    }
    let kind = Kind::of(robot, |name| object.contains_key(name))?;
    if kind == Kind::MotorAngles && object.contains_key("lengths") {
        return Err(format!(
            "the object has both lengths and motor angles: give the readings once, as \
             l1..l{cables} or lengths (m), or as m1..m{cables} (degrees)"
        ));
    }
    let names = kind.names(cables);
    if let Some(lengths) = object.get("lengths") {
        if let Some(name) = names.iter().find(|n| object.contains_key(n.as_str())) {
            return Err(format!(
                "the object has both lengths and {name}: give the readings once, as l1..l{cables} \
                 or as lengths"
            ));
        }
        let Ok(array) = serde_json::from_str::<Vec<Box<RawValue>>>(lengths.get()) else {
            return Err("lengths is not an array".to_owned());
        };
        if array.len() != cables {
            return Err(format!(
                "lengths has {} values; the robot has {cables} cables",
                array.len()
            ));
        }
        let values = array
            .iter()
            .enumerate()
            .map(|(i, v)| number(&format!("lengths[{i}]"), v.get()))
            .collect::<Result<_, _>>()?;
        return Ok((Kind::Lengths, values));
    }
    let values = names
        .iter()
        .map(|name| {
            object
                .get(name)
                .ok_or_else(|| {
                    format!(
                        "{name} is missing (expected {}1..{}{cables}{})",
                        kind.prefix(),
                        kind.prefix(),
                        if kind == Kind::Lengths {
                            " or lengths"
                        } else {
                            ""
                        }
                    )
                })
                .and_then(|v| number(name, v.get()))
        })
        .collect::<Result<_, _>>()?;
    Ok((kind, values))
}

/// The number of member `name` whose JSON text is `raw`. A JSON number is also a Rust float
/// literal, read to the nearest f64 (beyond f64's range: infinite, which the solver reports
/// as it reports it from CSV).
fn number(name: &str, raw: &str) -> Result<f64, String> {
    let text = raw.trim();
    match text.as_bytes().first() {
        Some(b'-' | b'0'..=b'9') => text.parse::<f64>().ok(),
        _ => None,
    }
    .ok_or_else(|| format!("{name} = {text} is not a number"))
}
