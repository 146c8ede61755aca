//! ISO 8608 road classes: displacement PSD G_d(n) = G_d(n0) (n/n0)^−w, n0 = 0.1 cycles/m,
//! waviness w = 2, over the band 0.011..2.83 cycles/m; the geometric-mean G_d(n0) of the
//! classes A..H is 16·10⁻⁶ m³ · 4^class (A 16, B 64, C 256, ..., H 262 144 ·10⁻⁶ m³).

/// Reference spatial frequency n0 [cycles/m].
pub const N0: f64 = 0.1;
/// Lower end of the band [cycles/m].
pub const N_MIN: f64 = 0.011;
/// Upper end of the band [cycles/m].
pub const N_MAX: f64 = 2.83;
/// Waviness w.
pub const WAVINESS: f64 = 2.0;

/// G_d(n0) [m³] of class 0..7 (A..H); `None` for other numbers.
pub fn class_gd0(class: i32) -> Option<f64> {
    (0..=7).contains(&class).then(|| 16e-6 * 4f64.powi(class))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_class_table_is_the_standards() {
        let table = [
            16.0, 64.0, 256.0, 1024.0, 4096.0, 16384.0, 65536.0, 262144.0,
        ];
        for (class, gd) in table.iter().enumerate() {
            let value = class_gd0(class as i32).unwrap();
            assert!((value - gd * 1e-6).abs() < 1e-18, "class {class}: {value}");
        }
        assert_eq!(class_gd0(8), None);
        assert_eq!(class_gd0(-1), None);
    }
}
