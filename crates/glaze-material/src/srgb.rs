//! Colours written in sRGB (`{ srgb = "#cc6633" }`, `{ srgb = [204, 102,
//! 51] }`), decoded exactly to the linear values glaze computes with.
//! They are constants of the file, so a parameter written this way is
//! still material-rate and a literal still constant-rate: the decoding
//! happens once, here, on the CPU.

use toml::Value;

/// The exact inverse of the sRGB transfer function (IEC 61966-2-1).
pub fn decode(encoded: f64) -> f64 {
    if encoded <= 0.04045 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB transfer function (IEC 61966-2-1): linear to encoded.
pub fn encode(linear: f64) -> f64 {
    if linear <= 0.0031308 {
        linear * 12.92
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// The linear components of an sRGB colour value: `"#rrggbb"` or
/// `"#rrggbbaa"`, or an array of 3 or 4 integer codes 0..=255. Alpha, the
/// fourth component, is a coverage and is not decoded.
pub fn parse(v: &Value) -> Result<Vec<f64>, String> {
    let codes: Vec<u8> = match v {
        Value::String(s) => {
            let hex = s
                .strip_prefix('#')
                .ok_or_else(|| format!("`{s}`: an sRGB hex colour starts with `#`"))?;
            if !(hex.len() == 6 || hex.len() == 8) || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(format!(
                    "`{s}`: expected `#rrggbb` or `#rrggbbaa` in hexadecimal digits"
                ));
            }
            (0..hex.len() / 2)
                .map(|i| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).expect("hex digits"))
                .collect()
        }
        Value::Array(items) => {
            if !(items.len() == 3 || items.len() == 4) {
                return Err(format!(
                    "an sRGB colour has 3 or 4 codes, not {}",
                    items.len()
                ));
            }
            items
                .iter()
                .map(|x| match x {
                    Value::Integer(i) if (0..=255).contains(i) => Ok(*i as u8),
                    other => Err(format!(
                        "sRGB codes are integers 0..=255, not {}",
                        match other {
                            Value::Integer(i) => i.to_string(),
                            o => o.type_str().to_string(),
                        }
                    )),
                })
                .collect::<Result<_, _>>()?
        }
        other => {
            return Err(format!(
                "an sRGB colour is \"#rrggbb\" or an array of codes, not {}",
                other.type_str()
            ));
        }
    };
    Ok(codes
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let x = *c as f64 / 255.0;
            if i < 3 { decode(x) } else { x }
        })
        .collect())
}

/// The `{ srgb = ... }` table, if `v` is one.
pub fn srgb_value(v: &Value) -> Option<&Value> {
    match v {
        Value::Table(t) if t.len() == 1 => t.get("srgb"),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_and_codes_decode_exactly() {
        let a = parse(&Value::String("#cc6633".into())).unwrap();
        let b = parse(&Value::Array(vec![204.into(), 102.into(), 51.into()])).unwrap();
        assert_eq!(a, b);
        assert!((a[0] - 0.603_827_338).abs() < 1e-8, "{a:?}");
        assert_eq!(parse(&Value::String("#000000".into())).unwrap(), [0.0; 3]);
        assert_eq!(parse(&Value::String("#ffffff".into())).unwrap(), [1.0; 3]);
        let alpha = parse(&Value::String("#ffffff80".into())).unwrap();
        assert_eq!(alpha[3], 128.0 / 255.0, "alpha is not decoded");
        assert!(parse(&Value::String("cc6633".into())).is_err());
        assert!(parse(&Value::Array(vec![256.into(), 0.into(), 0.into()])).is_err());
    }
}
