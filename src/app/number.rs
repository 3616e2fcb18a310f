//! How the panels and windows write numbers.

/// `text` without the sign of a negative zero: `-0.000` is `0.000`.
pub fn no_negative_zero(text: String) -> String {
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_owned(),
        _ => text,
    }
}

/// `x` with `decimals` decimals, never `-0.000`.
pub fn fixed(x: f64, decimals: usize) -> String {
    no_negative_zero(format!("{x:.decimals$}"))
}
