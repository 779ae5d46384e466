//! Short floats in written TOML. The `toml` crate writes an `f64` in its
//! positional form (`{}`), so `1e300` came out as 301 digits in a run
//! folder's `scenario.toml` and `1e-300` as 300 zeros. [`shorten`] rewrites
//! each such number outside strings in the shortest form that reads back to
//! the same bits (`{:e}`: `1e300`, `2.5e-9`) where that is shorter, and
//! leaves every other character as it was.

/// Floats written longer than this, whose exponent form is shorter, are
/// rewritten: `1000000000000000.0` becomes `1e15`; `0.000001` (short
/// enough) and `0.6283185307179586` (whose exponent form is longer) stay
/// as they are.
const LONG: usize = 17;

/// `text` (TOML written by the `toml` crate) with each long float outside a
/// string written as `{:e}`.
pub fn shorten(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    // the end of the last thing copied
    let mut copied = 0;
    while i < bytes.len() {
        // (bytes, not chars: a string may hold any character)
        let rest = &bytes[i..];
        // strings: skipped whole, their digits untouched
        let quote = [&b"\"\"\""[..], b"'''", b"\"", b"'"]
            .into_iter()
            .find(|q| rest.starts_with(q));
        if let Some(q) = quote {
            i += q.len();
            while i < bytes.len() && !bytes[i..].starts_with(q) {
                // a backslash escapes the next character in basic strings
                i += if q[0] == b'"' && bytes[i] == b'\\' {
                    2
                } else {
                    1
                };
            }
            i = (i + q.len()).min(bytes.len());
            // a multi-line string may end in one or two quotes of its
            // own, written just before its closing three (`""""`)
            if q.len() == 3 {
                let mut extra = 0;
                while extra < 2 && i < bytes.len() && bytes[i] == q[0] {
                    i += 1;
                    extra += 1;
                }
            }
            continue;
        }
        if bytes[i] == b'#' {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        let number = |b: u8| b.is_ascii_digit() || b == b'.' || b == b'-' || b == b'+';
        let starts = number(bytes[i]) && (i == 0 || !is_word(bytes[i - 1]));
        if !starts {
            i += 1;
            continue;
        }
        let start = i;
        while i < bytes.len() && number(bytes[i]) {
            i += 1;
        }
        let token = &text[start..i];
        // a value, not a key: not followed by `=`
        let is_key = text[i..].trim_start_matches([' ', '\t']).starts_with('=');
        // (`i` is past an ASCII token: a char boundary)
        let after_ok = i == bytes.len() || !is_word(bytes[i]);
        if token.len() > LONG && token.contains('.') && !is_key && after_ok {
            if let Ok(x) = token.parse::<f64>() {
                let short = format!("{x:e}");
                if short.len() < token.len()
                    && short
                        .parse::<f64>()
                        .is_ok_and(|y| y.to_bits() == x.to_bits())
                {
                    out.push_str(&text[copied..start]);
                    out.push_str(&short);
                    copied = i;
                }
            }
        }
    }
    out.push_str(&text[copied..]);
    out
}

/// A character that may be part of a bare key or a word.
fn is_word(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_' || b == b'-' || b == b'.'
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use serde::{Deserialize, Serialize};

    #[derive(Serialize, Deserialize, PartialEq, Debug)]
    struct T {
        x: f64,
        v: Vec<f64>,
        s: String,
        m: std::collections::BTreeMap<String, f64>,
    }

    fn written(t: &T) -> String {
        shorten(&toml::to_string(t).unwrap())
    }

    #[test]
    fn long_floats_get_short_and_strings_keys_and_integers_stay() {
        let digits = format!("1{}.0", "0".repeat(40));
        let t = T {
            x: 1e300,
            v: vec![
                1e-300,
                -2.5e-30,
                0.5,
                1e15,
                5e-324,
                0.6283185307179586,
                0.1 + 0.2,
            ],
            s: format!("keep {digits} and 0.000000000000000000001 as written, \"λ\" = 1.0"),
            m: [(digits.clone(), 1e-20)].into_iter().collect(),
        };
        let text = written(&t);
        assert!(text.contains("x = 1e300\n"), "{text}");
        assert!(
            text.contains(
                "[1e-300, -2.5e-30, 0.5, 1e15, 5e-324, 0.6283185307179586, 0.30000000000000004]"
            ),
            "{text}"
        );
        assert!(text.contains(&format!("keep {digits} and 0.000000000000000000001")));
        assert!(text.contains(&format!("\"{digits}\" = 1e-20")), "{text}");
        assert_eq!(toml::from_str::<T>(&text).unwrap(), t);
        let plain = "n = 123456789012345678\ny = 0.1\n";
        assert_eq!(shorten(plain), plain);
    }

    #[test]
    fn a_multi_line_string_that_ends_in_quotes_is_skipped_whole() {
        let digits = format!("1{}.0", "0".repeat(30));
        for end in ["\"", "\"\"", "'", "''"] {
            let t = T {
                x: 1e300,
                v: vec![],
                s: format!("two\nlines {digits} ending in {end}"),
                m: [("k".to_string(), 1e-30)].into_iter().collect(),
            };
            let text = written(&t);
            assert!(text.contains(&format!("lines {digits} ending")), "{text}");
            assert!(
                text.contains("x = 1e300") && text.contains("k = 1e-30"),
                "{text}"
            );
            assert_eq!(toml::from_str::<T>(&text).unwrap(), t);
        }
    }

    proptest! {
        #[test]
        fn every_float_reads_back_to_its_bits(bits in any::<u64>(), small in -320i32..310) {
            let a = f64::from_bits(bits);
            let x = if a.is_finite() { a } else { 1.0 };
            let y = 1.5f64 * 10f64.powi(small);
            let t = T { x, v: vec![y, -y], s: "a = 1.0".into(), m: Default::default() };
            let text = written(&t);
            let back: T = toml::from_str(&text).unwrap();
            prop_assert_eq!(back.x.to_bits(), x.to_bits());
            prop_assert_eq!(back.v[0].to_bits(), y.to_bits());
            prop_assert_eq!(back.v[1].to_bits(), (-y).to_bits());
            prop_assert!(text.lines().all(|l| l.len() < 80), "{}", text);
        }
    }
}
