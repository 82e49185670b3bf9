//! Exact rational coefficients: `i128` numerator and denominator in lowest
//! terms, with overflow as an absorbing state (like NaN) that a derivation
//! checks once at the end instead of at every operation.

use std::fmt;

/// A rational number `num / den` in lowest terms with `den > 0`, or the
/// overflow state (`den == 0`) that every operation propagates.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Q {
    num: i128,
    den: i128,
}

/// `gcd(|a|, |b|)` by Stein's binary algorithm (no division: 128-bit
/// division is a slow library call), in 64 bits when both fit.
fn gcd(a: i128, b: i128) -> i128 {
    let (a, b) = (a.unsigned_abs(), b.unsigned_abs());
    if a == 0 || b == 0 {
        return (a | b) as i128;
    }
    if let (Ok(a), Ok(b)) = (u64::try_from(a), u64::try_from(b)) {
        return binary_gcd_u64(a, b) as i128;
    }
    let shift = (a | b).trailing_zeros();
    let (mut a, mut b) = (a >> a.trailing_zeros(), b);
    while b != 0 {
        b >>= b.trailing_zeros();
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        b -= a;
    }
    (a << shift) as i128
}

/// `a / g` for `g > 0` dividing `a`: no division for 1, 64-bit division
/// when both fit (128-bit division is a slow library call).
#[inline]
fn exact_div(a: i128, g: i128) -> i128 {
    if g == 1 {
        return a;
    }
    if let (Ok(a), Ok(g)) = (i64::try_from(a), i64::try_from(g)) {
        return (a / g) as i128;
    }
    a / g
}

fn binary_gcd_u64(a: u64, b: u64) -> u64 {
    let shift = (a | b).trailing_zeros();
    let (mut a, mut b) = (a >> a.trailing_zeros(), b);
    while b != 0 {
        b >>= b.trailing_zeros();
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        b -= a;
    }
    a << shift
}

impl Q {
    /// 0.
    pub const ZERO: Q = Q { num: 0, den: 1 };
    /// 1.
    pub const ONE: Q = Q { num: 1, den: 1 };
    /// The overflow state.
    pub const OVERFLOW: Q = Q { num: 0, den: 0 };

    /// `num / den` in lowest terms (overflow when `den == 0`).
    pub fn new(num: i128, den: i128) -> Q {
        if den == 0 || num == i128::MIN || den == i128::MIN {
            return Q::OVERFLOW;
        }
        let g = gcd(num, den).max(1);
        let s = if den < 0 { -1 } else { 1 };
        Q {
            num: s * exact_div(num, g),
            den: s * exact_div(den, g),
        }
    }
    /// The integer `n`.
    pub fn int(n: i128) -> Q {
        Q::new(n, 1)
    }
    /// Numerator (0 in the overflow state).
    pub fn num(&self) -> i128 {
        self.num
    }
    /// Denominator (> 0; 0 in the overflow state).
    pub fn den(&self) -> i128 {
        self.den
    }
    /// `true` for 0.
    pub fn is_zero(&self) -> bool {
        self.num == 0 && self.den != 0
    }
    /// `true` in the overflow state.
    pub fn is_overflow(&self) -> bool {
        self.den == 0
    }
    /// `true` for a negative number.
    pub fn is_negative(&self) -> bool {
        self.num < 0
    }
    /// `true` for an integer.
    pub fn is_integer(&self) -> bool {
        self.den == 1
    }
    /// The nearest `f64` (NaN in the overflow state).
    pub fn to_f64(&self) -> f64 {
        if self.den == 0 {
            f64::NAN
        } else if let (Ok(n), Ok(d)) = (i64::try_from(self.num), i64::try_from(self.den)) {
            // the same value: both convert exactly below 2^53, and i64 to
            // f64 rounds as i128 to f64 does; the 64-bit path is native
            n as f64 / d as f64
        } else {
            self.num as f64 / self.den as f64
        }
    }
    /// `|self|`.
    pub fn abs(self) -> Q {
        Q {
            num: self.num.abs(),
            den: self.den,
        }
    }

    /// The decimal a person wrote that became `x`: the shortest decimal of
    /// at most 15 significant digits within 4 ulp of `x` (`0.2577` for
    /// `257.7 mm` read as `0.25770000000000004 m`), as an exact rational;
    /// `None` for a non-finite `x` or one no such decimal is near.
    pub fn from_decimal_f64(x: f64) -> Option<Q> {
        if !x.is_finite() {
            return None;
        }
        if x == 0.0 {
            return Some(Q::ZERO);
        }
        let ulp = f64::from_bits(x.abs().to_bits() + 1) - x.abs();
        for digits in 1..=15usize {
            let text = format!("{:.*e}", digits - 1, x);
            let Ok(y) = text.parse::<f64>() else { continue };
            if (y - x).abs() <= 4.0 * ulp {
                return Q::from_scientific(&text);
            }
        }
        None
    }

    /// `d.ddde±X` as an exact rational.
    fn from_scientific(text: &str) -> Option<Q> {
        let (mantissa, exp) = text.split_once('e')?;
        let exp: i32 = exp.parse().ok()?;
        let negative = mantissa.starts_with('-');
        let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
        let frac = mantissa.split_once('.').map_or(0, |(_, f)| f.len()) as i32;
        let m: i128 = digits.parse().ok()?;
        let m = if negative { -m } else { m };
        let shift = exp - frac;
        let ten = |k: u32| 10i128.checked_pow(k);
        if shift >= 0 {
            Some(Q::int(m.checked_mul(ten(shift as u32)?)?))
        } else {
            Some(Q::new(m, ten((-shift) as u32)?))
        }
    }
}

impl std::ops::Neg for Q {
    type Output = Q;
    fn neg(self) -> Q {
        Q {
            num: -self.num,
            den: self.den,
        }
    }
}
impl std::ops::Add for Q {
    type Output = Q;
    fn add(self, o: Q) -> Q {
        if self.den == 0 || o.den == 0 {
            return Q::OVERFLOW;
        }
        if self.den == 1 && o.den == 1 {
            return match self.num.checked_add(o.num) {
                Some(n) if n != i128::MIN => Q { num: n, den: 1 },
                _ => Q::OVERFLOW,
            };
        }
        let g = gcd(self.den, o.den);
        let (da, db) = (exact_div(self.den, g), exact_div(o.den, g));
        let num = self
            .num
            .checked_mul(db)
            .and_then(|a| o.num.checked_mul(da).and_then(|b| a.checked_add(b)));
        let den = self.den.checked_mul(db);
        match (num, den) {
            (Some(n), Some(d)) => Q::new(n, d),
            _ => Q::OVERFLOW,
        }
    }
}
impl std::ops::Sub for Q {
    type Output = Q;
    fn sub(self, o: Q) -> Q {
        self + -o
    }
}
impl std::ops::Mul for Q {
    type Output = Q;
    fn mul(self, o: Q) -> Q {
        if self.den == 0 || o.den == 0 {
            return Q::OVERFLOW;
        }
        if self.den == 1 && o.den == 1 {
            return match self.num.checked_mul(o.num) {
                Some(n) if n != i128::MIN => Q { num: n, den: 1 },
                _ => Q::OVERFLOW,
            };
        }
        let g1 = gcd(self.num, o.den).max(1);
        let g2 = gcd(o.num, self.den).max(1);
        let num = exact_div(self.num, g1).checked_mul(exact_div(o.num, g2));
        let den = exact_div(self.den, g2).checked_mul(exact_div(o.den, g1));
        // both in lowest terms, cross-reduced: the product is too
        match (num, den) {
            (Some(n), Some(d)) if n != i128::MIN => Q { num: n, den: d },
            _ => Q::OVERFLOW,
        }
    }
}
impl std::ops::Div for Q {
    type Output = Q;
    /// Overflow (the absorbing state) when `o` is 0.
    fn div(self, o: Q) -> Q {
        if o.num == 0 {
            return Q::OVERFLOW;
        }
        self * Q {
            num: o.den * o.num.signum(),
            den: o.num.abs(),
        }
    }
}

impl fmt::Display for Q {
    /// `3`, `-7/2`, or the decimal when the denominator is a power of ten
    /// times a power of two that ends (`0.2577`, `257.7`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 0 {
            return write!(f, "<overflow>");
        }
        if self.den == 1 {
            return write!(f, "{}", self.num);
        }
        // a terminating decimal: den = 2^a 5^b
        let (mut d, mut twos, mut fives) = (self.den, 0u32, 0u32);
        while d % 2 == 0 {
            d /= 2;
            twos += 1;
        }
        while d % 5 == 0 {
            d /= 5;
            fives += 1;
        }
        let places = twos.max(fives);
        if d == 1 && places <= 30 {
            let scale = 10i128.pow(places) / self.den;
            if let Some(n) = self.num.checked_mul(scale) {
                let sign = if n < 0 { "-" } else { "" };
                let n = n.unsigned_abs();
                let p = 10u128.pow(places);
                let frac = format!("{:0width$}", n % p, width = places as usize);
                return write!(f, "{sign}{}.{}", n / p, frac.trim_end_matches('0'));
            }
        }
        write!(f, "{}/{}", self.num, self.den)
    }
}

#[cfg(test)]
mod tests {
    use super::Q;
    use std::ops::{Add, Div, Mul, Sub};

    #[test]
    fn arithmetic_is_exact_and_overflow_absorbs() {
        let a = Q::new(1, 3);
        let b = Q::new(1, 6);
        assert_eq!(a.add(b), Q::new(1, 2));
        assert_eq!(a.mul(b), Q::new(1, 18));
        assert_eq!(a.sub(a), Q::ZERO);
        assert_eq!(Q::new(2, -4), Q::new(-1, 2));
        assert_eq!(a.div(b), Q::int(2));
        let big = Q::int(i128::MAX / 2);
        assert!(big.mul(Q::int(3)).is_overflow());
        assert!(big.mul(Q::int(3)).add(Q::ONE).is_overflow());
        assert!(Q::ONE.div(Q::ZERO).is_overflow());
    }

    /// The binary gcd agrees with Euclid's, in 64 and 128 bits.
    #[test]
    fn gcd_agrees_with_euclid() {
        fn euclid(mut a: i128, mut b: i128) -> i128 {
            a = a.abs();
            b = b.abs();
            while b != 0 {
                (a, b) = (b, a % b);
            }
            a
        }
        let mut x = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let a = (x as i128) * ((x >> 40) as i128) * if x & 1 == 0 { 1 } else { -1 };
            let b = ((x >> 3) as i128) * 6 * ((x >> 50) as i128 + 1);
            for (a, b) in [(a, b), (a as i64 as i128, b as i64 as i128), (a, 0), (0, b)] {
                assert_eq!(super::gcd(a, b), euclid(a, b), "{a} {b}");
            }
        }
    }

    #[test]
    fn decimals_come_back_as_written() {
        for (x, want) in [
            (257.7e-3, "0.2577"),
            (0.4, "0.4"),
            (-0.05, "-0.05"),
            (9.81, "9.81"),
            (0.02667, "0.02667"),
            (1500.0, "1500"),
            (0.1 + 0.2, "0.3"),
        ] {
            let q = Q::from_decimal_f64(x).unwrap();
            assert_eq!(q.to_string(), want, "{x:e}");
            assert!((q.to_f64() - x).abs() <= 4.0 * f64::EPSILON * x.abs());
        }
        assert_eq!(Q::new(1, 3).to_string(), "1/3");
        assert_eq!(Q::new(-7, 2).to_string(), "-3.5");
        assert!(Q::from_decimal_f64(std::f64::consts::PI).is_none());
        assert!(Q::from_decimal_f64(f64::NAN).is_none());
    }
}
