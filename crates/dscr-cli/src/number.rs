//! Numbers in and out of CSV: full round-trip precision out, clear messages in.

/// `value` with the shortest digits that read back to the same f64; exponent notation for very
/// large or small magnitudes, `inf`/`-inf`/`NaN` as Rust reads them back.
pub fn format(value: f64) -> String {
    let mut text = String::new();
    write(&mut text, value);
    text
}

/// [`format`] appended to `out`, without allocating: [`dscr::Shortest`], as the library
/// writes numbers in its messages.
pub fn write(out: &mut impl std::fmt::Write, value: f64) {
    // Writing to a String or a byte buffer cannot fail.
    let _ = write!(out, "{}", dscr::Shortest(value));
}

/// The number in `field` when it is one, with no message built: the fast path of [`parse`].
pub fn parse_fast(field: &str) -> Option<f64> {
    field.trim().parse().ok()
}

/// The number in `field` of `column`, or a message that names the column and the text.
pub fn parse(column: &str, field: &str) -> Result<f64, String> {
    let text = field.trim();
    if text.is_empty() {
        return Err(format!("{column} is empty"));
    }
    text.parse::<f64>()
        .map_err(|_| format!("{column} = {text:?} is not a number"))
}

/// `n` and `noun`, plural unless `n` is 1: "1 path point", "3 path points".
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_singular_only_for_one() {
        assert_eq!(count(1, "path point"), "1 path point");
        assert_eq!(count(0, "row"), "0 rows");
        assert_eq!(count(200, "path point"), "200 path points");
    }

    #[test]
    fn formatted_numbers_read_back_exactly() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -4.0,
            0.1,
            1.0 / 3.0,
            5.385164807134504,
            1e-7,
            1e300,
            -2.5e-300,
            f64::MIN_POSITIVE,
            4.9e-324,
            1e16,
            123456789.123,
        ] {
            let text = format(v);
            assert_eq!(text.parse::<f64>().ok(), Some(v), "{v} -> {text}");
        }
        assert_eq!(format(f64::INFINITY), "inf");
        assert_eq!(format(2.5), "2.5");
        assert_eq!(format(1e-7), "1e-7");
    }

    #[test]
    fn bad_fields_are_named() {
        assert_eq!(parse("l2", " "), Err("l2 is empty".to_owned()));
        assert_eq!(
            parse("x", "abc"),
            Err("x = \"abc\" is not a number".to_owned())
        );
        assert_eq!(parse("x", " 1.5 "), Ok(1.5));
    }
}
