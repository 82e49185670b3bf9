//! Units at the edges: `"800 mm"`, `"90 deg"`, `"4 kg"` -> SI `f64`, and back.
//!
//! This is the only module that knows units; everything inside the crate is
//! SI (m, rad, kg, kg m^2, m/s^2, m/s, rad/s, N, N m, s).
//!
//! # Exactness
//! - A power-of-ten unit (mm, cm, km, um, mrad, g, t, kN, N mm, ms, g mm^2, ...)
//!   shifts the decimal exponent of the text, which is then parsed once, so the
//!   result is the correctly rounded double of the decimal value:
//!   `parse("257.7 mm", Length)` is bit for bit the literal `0.2577`.
//! - Degrees are converted as `(v / 180) * pi`, so `"90 deg"` is exactly
//!   [`std::f64::consts::FRAC_PI_2`] and `"180 deg"` exactly `PI`.
//! - The formatters ([`format_length`], [`format_angle`]) write mm or deg only
//!   when parsing the text gives back the same `f64` bit for bit.
//!
//! ```
//! use kinodyn::units::{parse, Dimension};
//! assert_eq!(parse("257.7 mm", Dimension::Length).unwrap(), 0.2577);
//! assert_eq!(parse("90°", Dimension::Angle).unwrap(), std::f64::consts::FRAC_PI_2);
//! assert_eq!(parse("0.1", Dimension::Length).unwrap(), 0.1);
//! ```

use crate::error::{Error, Result};
use std::f64::consts::{PI, TAU};

/// The physical dimension a quantity must have.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dimension {
    /// Metres.
    Length,
    /// Radians.
    Angle,
    /// Kilograms.
    Mass,
    /// Moment of inertia, kg m^2.
    Inertia,
    /// m/s^2.
    Acceleration,
    /// rad/s^2.
    AngularAcceleration,
    /// m/s.
    LinearVelocity,
    /// rad/s.
    AngularVelocity,
    /// Newtons.
    Force,
    /// Newton metres.
    Torque,
    /// Seconds.
    Time,
    /// Density, kg/m^3.
    Density,
    /// A pure number (no unit accepted).
    Dimensionless,
}

impl Dimension {
    /// The dimension with an article, for messages: `"a length"`, `"an angle"`.
    pub fn name(self) -> &'static str {
        match self {
            Dimension::Length => "a length",
            Dimension::Angle => "an angle",
            Dimension::Mass => "a mass",
            Dimension::Inertia => "a moment of inertia",
            Dimension::Acceleration => "an acceleration",
            Dimension::AngularAcceleration => "an angular acceleration",
            Dimension::LinearVelocity => "a linear velocity",
            Dimension::AngularVelocity => "an angular velocity",
            Dimension::Force => "a force",
            Dimension::Torque => "a torque",
            Dimension::Time => "a time",
            Dimension::Density => "a density",
            Dimension::Dimensionless => "a plain number",
        }
    }

    /// The SI unit a bare number is taken in (`""` for a plain number).
    pub fn si_unit(self) -> &'static str {
        match self {
            Dimension::Length => "m",
            Dimension::Angle => "rad",
            Dimension::Mass => "kg",
            Dimension::Inertia => "kg m^2",
            Dimension::Acceleration => "m/s^2",
            Dimension::AngularAcceleration => "rad/s^2",
            Dimension::LinearVelocity => "m/s",
            Dimension::AngularVelocity => "rad/s",
            Dimension::Force => "N",
            Dimension::Torque => "N m",
            Dimension::Time => "s",
            Dimension::Density => "kg/m^3",
            Dimension::Dimensionless => "",
        }
    }

    /// The unit symbols accepted for this dimension, as printed in messages.
    pub fn accepted_units(self) -> Vec<&'static str> {
        UNITS
            .iter()
            .filter(|u| u.dim == self)
            .map(|u| u.symbol)
            .collect()
    }
}

/// How a unit converts its number to SI.
#[derive(Clone, Copy, Debug)]
enum Scale {
    /// Multiply by `10^k`, done exactly by shifting the decimal exponent.
    Pow10(i32),
    /// Multiply by a factor (inch, foot, turn, minute, standard gravity).
    Factor(f64),
    /// `(v / 180) * pi`.
    Degrees,
    /// Revolutions per minute: `(v / 60) * 2 pi`.
    Rpm,
}

struct UnitDef {
    /// Printed symbol.
    symbol: &'static str,
    /// Accepted spellings, in normalised form (see [`normalise_unit`]).
    keys: &'static [&'static str],
    dim: Dimension,
    scale: Scale,
}

const fn u(
    symbol: &'static str,
    keys: &'static [&'static str],
    dim: Dimension,
    scale: Scale,
) -> UnitDef {
    UnitDef {
        symbol,
        keys,
        dim,
        scale,
    }
}

use Dimension as D;
use Scale::{Degrees, Factor, Pow10, Rpm};

const UNITS: &[UnitDef] = &[
    u("m", &["m"], D::Length, Pow10(0)),
    u("mm", &["mm"], D::Length, Pow10(-3)),
    u("cm", &["cm"], D::Length, Pow10(-2)),
    u("km", &["km"], D::Length, Pow10(3)),
    u("um", &["um"], D::Length, Pow10(-6)),
    u("in", &["in"], D::Length, Factor(0.0254)),
    u("ft", &["ft"], D::Length, Factor(0.3048)),
    u("rad", &["rad"], D::Angle, Pow10(0)),
    u("deg", &["deg", "°", "degree", "degrees"], D::Angle, Degrees),
    u("mrad", &["mrad"], D::Angle, Pow10(-3)),
    u("rev", &["rev", "turn", "turns"], D::Angle, Factor(TAU)),
    u("kg", &["kg"], D::Mass, Pow10(0)),
    u("g", &["g"], D::Mass, Pow10(-3)),
    u("t", &["t"], D::Mass, Pow10(3)),
    u("kg m^2", &["kgm2"], D::Inertia, Pow10(0)),
    u("kg mm^2", &["kgmm2"], D::Inertia, Pow10(-6)),
    u("g mm^2", &["gmm2"], D::Inertia, Pow10(-9)),
    u("g cm^2", &["gcm2"], D::Inertia, Pow10(-7)),
    u("m/s^2", &["m/s2"], D::Acceleration, Pow10(0)),
    u("mm/s^2", &["mm/s2"], D::Acceleration, Pow10(-3)),
    u("g0", &["g0"], D::Acceleration, Factor(9.80665)),
    u("m/s", &["m/s"], D::LinearVelocity, Pow10(0)),
    u("mm/s", &["mm/s"], D::LinearVelocity, Pow10(-3)),
    u("rad/s", &["rad/s"], D::AngularVelocity, Pow10(0)),
    u("deg/s", &["deg/s", "°/s"], D::AngularVelocity, Degrees),
    u("rpm", &["rpm"], D::AngularVelocity, Rpm),
    u("rad/s^2", &["rad/s2"], D::AngularAcceleration, Pow10(0)),
    u(
        "deg/s^2",
        &["deg/s2", "°/s2"],
        D::AngularAcceleration,
        Degrees,
    ),
    u("N", &["N"], D::Force, Pow10(0)),
    u("kN", &["kN"], D::Force, Pow10(3)),
    u("N m", &["Nm"], D::Torque, Pow10(0)),
    u("N mm", &["Nmm"], D::Torque, Pow10(-3)),
    u("s", &["s"], D::Time, Pow10(0)),
    u("ms", &["ms"], D::Time, Pow10(-3)),
    u("min", &["min"], D::Time, Factor(60.0)),
    u("kg/m^3", &["kg/m3"], D::Density, Pow10(0)),
    u("g/cm^3", &["g/cm3"], D::Density, Pow10(3)),
];

/// Drops spaces, `*`, `·`, `^` and maps `²` to `2`, `µ`/`μ` to `u`, so that
/// `kg m^2`, `kg*m^2`, `kg·m²` and `kg m2` all read `kgm2`.
fn normalise_unit(unit: &str) -> String {
    unit.chars()
        .filter(|c| !c.is_whitespace() && !matches!(c, '*' | '·' | '⋅' | '^'))
        .map(|c| match c {
            '²' => '2',
            'µ' | 'μ' => 'u',
            c => c,
        })
        .collect()
}

fn find_unit(unit: &str) -> Option<&'static UnitDef> {
    let key = normalise_unit(unit);
    UNITS.iter().find(|u| u.keys.contains(&key.as_str()))
}

/// A decimal number `(-1)^neg * digits * 10^exp`, exactly as written.
#[derive(Clone, Debug, PartialEq)]
struct Decimal {
    neg: bool,
    digits: String,
    exp: i64,
}

impl Decimal {
    /// Reads `[+-]digits[.digits][(e|E)[+-]digits]` from the start of `s`;
    /// returns the number and the byte length consumed.
    fn scan(s: &str) -> Option<(Decimal, usize)> {
        let b = s.as_bytes();
        let mut i = 0;
        let mut neg = false;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            neg = b[i] == b'-';
            i += 1;
        }
        let mut digits = String::new();
        let mut frac_len: i64 = 0;
        let mut any = false;
        while i < b.len() && b[i].is_ascii_digit() {
            digits.push(b[i] as char);
            any = true;
            i += 1;
        }
        if i < b.len() && b[i] == b'.' {
            i += 1;
            while i < b.len() && b[i].is_ascii_digit() {
                digits.push(b[i] as char);
                frac_len += 1;
                any = true;
                i += 1;
            }
        }
        if !any {
            return None;
        }
        let mut exp: i64 = 0;
        if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
            let mut j = i + 1;
            let mut eneg = false;
            if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                eneg = b[j] == b'-';
                j += 1;
            }
            if j < b.len() && b[j].is_ascii_digit() {
                let mut e: i64 = 0;
                while j < b.len() && b[j].is_ascii_digit() {
                    // Saturate: beyond 10^7 every double is 0 or infinite anyway.
                    e = (e * 10 + i64::from(b[j] - b'0')).min(10_000_000);
                    j += 1;
                }
                exp = if eneg { -e } else { e };
                i = j;
            }
        }
        let trimmed = digits.trim_start_matches('0');
        let digits = if trimmed.is_empty() {
            "0".to_string()
        } else {
            trimmed.to_string()
        };
        Some((
            Decimal {
                neg,
                digits,
                exp: exp - frac_len,
            },
            i,
        ))
    }

    /// The correctly rounded double of `self * 10^shift`.
    fn to_f64_shifted(&self, shift: i64) -> f64 {
        let text = format!(
            "{}{}e{}",
            if self.neg { "-" } else { "" },
            self.digits,
            self.exp + shift
        );
        // The text is digits and an exponent; Rust's parser accepts it.
        text.parse::<f64>().unwrap_or(f64::NAN)
    }

    /// The decimal of the shortest round-trip representation of `v` (finite).
    fn of_f64(v: f64) -> Option<Decimal> {
        let text = format!("{v:?}");
        match Decimal::scan(&text) {
            Some((d, n)) if n == text.len() => Some(d),
            _ => None,
        }
    }

    /// Plain positional notation (`123.45`, `0.001`, `1200`), or `None` when
    /// that would need more than `max_len` characters.
    fn to_plain(&self, max_len: usize) -> Option<String> {
        let sign = if self.neg { "-" } else { "" };
        let digits = self.digits.trim_end_matches('0');
        if digits.is_empty() {
            return Some(format!("{sign}0"));
        }
        let exp = self.exp + (self.digits.len() - digits.len()) as i64;
        let n = digits.len() as i64;
        let body = if exp >= 0 {
            if n + exp > max_len as i64 {
                return None;
            }
            format!("{digits}{}", "0".repeat(exp as usize))
        } else if -exp < n {
            let split = (n + exp) as usize;
            format!("{}.{}", &digits[..split], &digits[split..])
        } else {
            let zeros = -exp - n;
            if zeros + n + 2 > max_len as i64 {
                return None;
            }
            format!("0.{}{digits}", "0".repeat(zeros as usize))
        };
        if body.len() > max_len {
            return None;
        }
        Some(format!("{sign}{body}"))
    }
}

fn qerr(input: &str, msg: String) -> Error {
    Error::Quantity {
        input: input.to_string(),
        msg,
    }
}

/// Parses a quantity of dimension `dim` into SI units.
///
/// A bare number is SI. Units (spaces between the number and the unit, and
/// inside compound units, are optional):
///
/// | dimension | units |
/// |---|---|
/// | length | m, mm, cm, km, um (µm), in, ft |
/// | angle | rad, deg (°), mrad, rev (turn) |
/// | mass | kg, g, t |
/// | inertia | kg m^2 (kg*m^2, kg·m², kg m2), kg mm^2, g mm^2, g cm^2 |
/// | acceleration | m/s^2, mm/s^2, g0 (9.80665 m/s^2) |
/// | linear velocity | m/s, mm/s |
/// | angular velocity | rad/s, deg/s, rpm |
/// | force | N, kN |
/// | torque | N m (N*m, Nm, N·m), N mm |
/// | time | s, ms, min |
/// | density | kg/m^3, g/cm^3 |
///
/// Errors ([`Error::Quantity`]): empty input, not a number, not finite (NaN,
/// infinity or overflow), an unknown unit (the message lists the accepted
/// ones and suggests the nearest), or a unit of another dimension.
pub fn parse(input: &str, dim: Dimension) -> Result<f64> {
    let text = input.trim();
    if text.is_empty() {
        return Err(qerr(input, format!("empty; expected {}", dim.name())));
    }
    let unsigned = text.trim_start_matches(['+', '-']).to_ascii_lowercase();
    if unsigned.starts_with("inf") || unsigned.starts_with("nan") {
        return Err(qerr(input, format!("\"{text}\" is not finite")));
    }
    // no number, or the rest of a mistyped one where the unit would be
    let scanned =
        Decimal::scan(text).filter(|(_, used)| !malformed_number_tail(text[*used..].trim()));
    let Some((dec, used)) = scanned else {
        return Err(qerr(
            input,
            format!(
                "\"{text}\" is not a number (expected {} such as \"{}\")",
                dim.name(),
                example(dim)
            ),
        ));
    };
    let unit = text[used..].trim();
    let value = if unit.is_empty() {
        dec.to_f64_shifted(0)
    } else {
        let Some(def) = find_unit(unit) else {
            return Err(qerr(input, unknown_unit_msg(unit, dim)));
        };
        if def.dim != dim {
            return Err(qerr(
                input,
                format!(
                    "\"{text}\" is {}, but {} is expected",
                    def.dim.name(),
                    dim.name()
                ),
            ));
        }
        match def.scale {
            Pow10(k) => dec.to_f64_shifted(i64::from(k)),
            Factor(f) => dec.to_f64_shifted(0) * f,
            Degrees => (dec.to_f64_shifted(0) / 180.0) * PI,
            Rpm => (dec.to_f64_shifted(0) / 60.0) * TAU,
        }
    };
    if !value.is_finite() {
        return Err(qerr(input, format!("\"{text}\" is not finite")));
    }
    Ok(value)
}

/// Whether the text after the longest number is the rest of a mistyped
/// number rather than a unit: `1.2.3` leaves `.3`, `1 2` leaves `2`, `1e`
/// or `1e+` leave an exponent without digits, `0x10` a radix prefix.
fn malformed_number_tail(unit: &str) -> bool {
    let mut chars = unit.chars();
    match chars.next() {
        None => false,
        Some(c) if c.is_ascii_digit() || matches!(c, '.' | '+' | '-' | '_' | 'e' | 'E') => {
            // no unit starts with a digit, a sign or a point; `e`/`E` start
            // none either (an exponent without its digits)
            !(matches!(c, 'e' | 'E') && chars.as_str().chars().any(char::is_alphabetic))
        }
        Some('x' | 'X' | 'o' | 'b') => {
            let rest = chars.as_str();
            !rest.is_empty() && rest.chars().all(|c| c.is_ascii_hexdigit() || c == '_')
        }
        Some(_) => false,
    }
}

/// An example quantity of `dim` for messages (`"800 mm"`, `"4 kg"`).
pub(crate) fn example(dim: Dimension) -> &'static str {
    match dim {
        Dimension::Length => "800 mm",
        Dimension::Angle => "90 deg",
        Dimension::Mass => "4 kg",
        Dimension::Inertia => "0.0167 kg m^2",
        Dimension::Acceleration => "9.81 m/s^2",
        Dimension::AngularAcceleration => "360 deg/s^2",
        Dimension::LinearVelocity => "0.5 m/s",
        Dimension::AngularVelocity => "180 deg/s",
        Dimension::Force => "10 N",
        Dimension::Torque => "2 N m",
        Dimension::Time => "1.5 s",
        Dimension::Density => "2700 kg/m^3",
        Dimension::Dimensionless => "0.5",
    }
}

fn unknown_unit_msg(unit: &str, dim: Dimension) -> String {
    let accepted = dim.accepted_units();
    if accepted.is_empty() {
        return format!("unknown unit \"{unit}\": {} takes no unit", dim.name());
    }
    let keys: Vec<&str> = UNITS
        .iter()
        .filter(|u| u.dim == dim)
        .flat_map(|u| u.keys.iter().copied().chain([u.symbol]))
        .collect();
    let hint = match nearest(unit, keys.iter().copied()) {
        Some(s) => {
            let sym = find_unit(s).map(|d| d.symbol).unwrap_or(s);
            format!("; did you mean \"{sym}\"?")
        }
        None => String::new(),
    };
    format!(
        "unknown unit \"{unit}\" for {}{hint} (accepted: {})",
        dim.name(),
        accepted.join(", ")
    )
}

/// Edit distance between two strings, by characters: insertions, deletions,
/// substitutions and swaps of two neighbours (`"nmae"` is one edit from
/// `"name"`), each counting 1 (the optimal-string-alignment distance).
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // three rows of the dynamic-programming table: i - 2, i - 1 and i
    let mut before: Vec<usize> = (0..=b.len()).collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            let mut d = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
            if i > 0 && j > 0 && *ca == b[j - 1] && a[i - 1] == *cb {
                d = d.min(before[j - 1] + 1);
            }
            cur[j + 1] = d;
        }
        before = std::mem::replace(&mut prev, cur);
    }
    prev[b.len()]
}

/// The candidate closest to `word` (edit distance, case-insensitive), if it is
/// close enough to be a plausible typo (at most 2 edits, and fewer than the
/// word's length). Used for "did you mean" hints across the crate.
pub fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let w = word.to_lowercase();
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        let d = edit_distance(&w, &c.to_lowercase());
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    let limit = 2.min(w.chars().count().saturating_sub(1)).max(1);
    best.filter(|(d, _)| *d <= limit).map(|(_, c)| c)
}

/// The shortest text that parses back to `value` exactly (Rust's round-trip
/// `Debug` form: `0.2577`, `1e-7`, `4.0`). Also a valid TOML float for finite values.
pub fn format_si(value: f64) -> String {
    format!("{value:?}")
}

/// `value` (m) as `"257.7 mm"` when that text parses back bit for bit and is
/// short; otherwise the bare SI number ([`format_si`]). Zero is written bare.
pub fn format_length(value: f64) -> String {
    if value != 0.0 && value.is_finite() {
        if let Some(d) = Decimal::of_f64(value) {
            let mm = Decimal {
                exp: d.exp + 3,
                ..d
            };
            if let Some(plain) = mm.to_plain(16) {
                let text = format!("{plain} mm");
                if parse(&text, Dimension::Length).ok().map(f64::to_bits) == Some(value.to_bits()) {
                    return text;
                }
            }
        }
    }
    format_si(value)
}

/// `value` (rad) as `"90 deg"` when a degree value of at most 12 significant
/// digits parses back bit for bit; otherwise the bare SI number. Zero is written bare.
pub fn format_angle(value: f64) -> String {
    if value != 0.0 && value.is_finite() {
        let deg = value / PI * 180.0;
        for sig in 1..=12usize {
            let sci = format!("{:.*e}", sig - 1, deg);
            let Some(plain) = Decimal::scan(&sci).and_then(|(d, _)| d.to_plain(16)) else {
                continue;
            };
            let text = format!("{plain} deg");
            if parse(&text, Dimension::Angle).ok().map(f64::to_bits) == Some(value.to_bits()) {
                return text;
            }
        }
    }
    format_si(value)
}

/// A value of dimension `dim` as text that parses back to it exactly: mm for
/// lengths and deg for angles where exact ([`format_length`], [`format_angle`]),
/// the bare SI number otherwise.
pub fn format_quantity(value: f64, dim: Dimension) -> String {
    match dim {
        Dimension::Length => format_length(value),
        Dimension::Angle => format_angle(value),
        _ => format_si(value),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn p(s: &str, d: Dimension) -> f64 {
        parse(s, d).unwrap()
    }
    fn msg(s: &str, d: Dimension) -> String {
        match parse(s, d) {
            Err(Error::Quantity { msg, .. }) => msg,
            other => panic!("{s}: expected a quantity error, got {other:?}"),
        }
    }

    #[test]
    fn lengths_are_exact_decimal_shifts() {
        assert_eq!(p("257.7 mm", D::Length).to_bits(), 0.2577_f64.to_bits());
        assert_eq!(p("800 mm", D::Length), 0.8);
        assert_eq!(p("800mm", D::Length), 0.8);
        assert_eq!(p("-157.7mm", D::Length), -0.1577);
        assert_eq!(p("1e-3 m", D::Length), 1e-3);
        assert_eq!(p("0.1", D::Length), 0.1);
        assert_eq!(p("  12.5 cm ", D::Length), 0.125);
        assert_eq!(p("1.5 km", D::Length), 1500.0);
        assert_eq!(p("3 um", D::Length), 3e-6);
        assert_eq!(p("3 µm", D::Length), 3e-6);
        assert_eq!(p("2 in", D::Length), 2.0 * 0.0254);
        assert_eq!(p("1 ft", D::Length), 0.3048);
        assert_eq!(p("+.5 mm", D::Length), 0.0005);
        assert_eq!(p("5. mm", D::Length), 0.005);
        assert_eq!(p("1.2E+2mm", D::Length), 0.12);
        // Multiplying by 0.001 would not be exact for every value.
        for s in ["0.1", "257.7", "123.456", "-0.3", "0.00007", "999.999"] {
            let want: f64 = format!("{s}e-3").parse().unwrap();
            assert_eq!(
                p(&format!("{s} mm"), D::Length).to_bits(),
                want.to_bits(),
                "{s}"
            );
        }
    }

    #[test]
    fn angles() {
        assert_eq!(p("90 deg", D::Angle), FRAC_PI_2);
        assert_eq!(p("90°", D::Angle), FRAC_PI_2);
        assert_eq!(p("90 °", D::Angle), FRAC_PI_2);
        assert_eq!(p("180 deg", D::Angle), PI);
        assert_eq!(p("-180deg", D::Angle), -PI);
        assert_eq!(p("1.5 rad", D::Angle), 1.5);
        assert_eq!(p("2 mrad", D::Angle), 0.002);
        assert_eq!(p("1 rev", D::Angle), TAU);
        assert_eq!(p("0.5 turn", D::Angle), PI);
        assert_eq!(p("0.1", D::Angle), 0.1);
    }

    #[test]
    fn other_dimensions() {
        assert_eq!(p("4 kg", D::Mass), 4.0);
        assert_eq!(p("150 g", D::Mass), 0.15);
        assert_eq!(p("2 t", D::Mass), 2000.0);
        for s in [
            "0.0167 kg m^2",
            "0.0167 kg*m^2",
            "0.0167 kg·m²",
            "0.0167 kg m2",
            "0.0167kgm^2",
        ] {
            assert_eq!(p(s, D::Inertia), 0.0167, "{s}");
        }
        assert_eq!(p("504 kg mm^2", D::Inertia), 5.04e-4);
        assert_eq!(p("504 g mm^2", D::Inertia), 5.04e-7);
        assert_eq!(p("5.04 g cm^2", D::Inertia), 5.04e-7);
        assert_eq!(p("9.81 m/s^2", D::Acceleration), 9.81);
        assert_eq!(p("9810 mm/s^2", D::Acceleration), 9.81);
        assert_eq!(p("1 g0", D::Acceleration), 9.80665);
        assert_eq!(p("500 mm/s", D::LinearVelocity), 0.5);
        assert_eq!(p("2 m / s", D::LinearVelocity), 2.0);
        assert_eq!(p("180 deg/s", D::AngularVelocity), PI);
        assert_eq!(p("3 rad/s", D::AngularVelocity), 3.0);
        assert_eq!(p("60 rpm", D::AngularVelocity), TAU);
        assert_eq!(p("2 kN", D::Force), 2000.0);
        assert_eq!(p("3 N", D::Force), 3.0);
        for s in ["2 N m", "2 N*m", "2 Nm", "2 N·m"] {
            assert_eq!(p(s, D::Torque), 2.0, "{s}");
        }
        assert_eq!(p("1500 N mm", D::Torque), 1.5);
        assert_eq!(p("2 ms", D::Time), 0.002);
        assert_eq!(p("2 min", D::Time), 120.0);
        assert_eq!(p("0.5 s", D::Time), 0.5);
        assert_eq!(p("0.5", D::Dimensionless), 0.5);
    }

    #[test]
    fn errors_say_what_is_wrong() {
        assert_eq!(msg("", D::Length), "empty; expected a length");
        assert_eq!(msg("   ", D::Angle), "empty; expected an angle");
        assert!(
            msg("abc", D::Length)
                .starts_with("\"abc\" is not a number (expected a length such as \"800 mm\")")
        );
        assert!(msg("mm", D::Length).contains("is not a number"));
        assert_eq!(msg("nan", D::Length), "\"nan\" is not finite");
        assert_eq!(msg("-inf mm", D::Length), "\"-inf mm\" is not finite");
        assert_eq!(msg("1e400", D::Length), "\"1e400\" is not finite");
        assert_eq!(
            msg("3 mmm", D::Length),
            "unknown unit \"mmm\" for a length; did you mean \"mm\"? (accepted: m, mm, cm, km, um, in, ft)"
        );
        assert!(msg("3 dge", D::Angle).contains("did you mean \"deg\"?"));
        assert_eq!(
            msg("3 furlong", D::Length),
            "unknown unit \"furlong\" for a length (accepted: m, mm, cm, km, um, in, ft)"
        );
        assert_eq!(
            msg("800 mm", D::Angle),
            "\"800 mm\" is a length, but an angle is expected"
        );
        assert_eq!(
            msg("90 deg", D::Length),
            "\"90 deg\" is an angle, but a length is expected"
        );
        assert_eq!(
            msg("4 kg", D::Inertia),
            "\"4 kg\" is a mass, but a moment of inertia is expected"
        );
        assert_eq!(
            msg("2 mm", D::Dimensionless),
            "\"2 mm\" is a length, but a plain number is expected"
        );
        assert_eq!(
            msg("2 xy", D::Dimensionless),
            "unknown unit \"xy\": a plain number takes no unit"
        );
        let e = parse("800 mm", D::Angle).unwrap_err().to_string();
        assert_eq!(
            e,
            "cannot read `800 mm`: \"800 mm\" is a length, but an angle is expected"
        );
    }

    #[test]
    fn nearest_suggests_only_close_words() {
        assert_eq!(nearest("maas", ["mass", "com", "inertia"]), Some("mass"));
        assert_eq!(nearest("scar", ["scara"]), Some("scara"));
        assert_eq!(nearest("zzzzzz", ["mass", "com"]), None);
        assert_eq!(nearest("x", ["y"]), Some("y"));
        // a swap of neighbours is one edit
        assert_eq!(edit_distance("nmae", "name"), 1);
        assert_eq!(edit_distance("ab", "ba"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(
            nearest("veolcity", ["velocity", "effort"]),
            Some("velocity")
        );
    }

    #[test]
    fn formatters_round_trip_bit_for_bit() {
        assert_eq!(format_length(0.2577), "257.7 mm");
        assert_eq!(format_length(-0.1577), "-157.7 mm");
        assert_eq!(format_length(0.8), "800 mm");
        assert_eq!(format_length(0.0), "0.0");
        assert_eq!(format_length(1e-30), "1e-30");
        assert_eq!(format_angle(FRAC_PI_2), "90 deg");
        assert_eq!(format_angle(PI), "180 deg");
        assert_eq!(format_angle(-PI), "-180 deg");
        assert_eq!(format_angle(0.0), "0.0");
        assert_eq!(format_angle(0.1), "0.1");
        assert_eq!(format_si(0.2577), "0.2577");
        assert_eq!(format_si(4.0), "4.0");
        assert_eq!(format_quantity(4.0, D::Mass), "4.0");
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..2000 {
            let v: f64 = rng.random_range(-10.0..10.0) * 10f64.powi(rng.random_range(-8..4));
            for d in [D::Length, D::Angle, D::Mass] {
                let t = format_quantity(v, d);
                assert_eq!(parse(&t, d).unwrap().to_bits(), v.to_bits(), "{v} -> {t}");
            }
        }
        for deg in [-270.0, -90.0, 30.0, 45.0, 60.0, 120.0, 12.5] {
            let v = deg / 180.0 * PI;
            assert_eq!(format_angle(v), format!("{deg} deg"));
        }
    }
}
