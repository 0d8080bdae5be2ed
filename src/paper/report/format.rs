//! Numbers as the report writes them: short, and exact enough to compare.

/// `x` to 4 significant digits without trailing zeros, in plain notation where that stays short.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "n/a".into()
        } else {
            x.to_string()
        };
    }
    if x == 0.0 {
        return "0".into();
    }
    let magnitude = x.abs().log10().floor();
    if (-3.0..5.0).contains(&magnitude) {
        let decimals = (3.0 - magnitude).max(0.0) as usize;
        trim_zeros(&format!("{x:.decimals$}")).to_owned()
    } else {
        let s = format!("{x:.3e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        format!("{}e{exponent}", trim_zeros(mantissa))
    }
}

/// "1.500" -> "1.5", "2.000" -> "2"; integers unchanged.
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_exact_enough() {
        assert_eq!(num(1e5), "1e5");
        assert_eq!(num(316.227766), "316.2");
        assert_eq!(num(0.4), "0.4");
        assert_eq!(num(0.009399961), "0.0094");
        assert_eq!(num(3.576391895e-6), "3.576e-6");
        assert_eq!(num(-0.5010886), "-0.5011");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(f64::NAN), "n/a");
    }
}
