//! Codec parameters: each codec declares its parameters as data ([`ParamSpec`]), and every
//! front end (CLI `--set key=value`, the web UI's JSON) is validated against that declaration
//! in one place, so a typo or an out-of-range value gets the same message everywhere.

use crate::error::{Error, Result};
use serde::Serialize;
use std::collections::BTreeMap;

/// What values a parameter takes.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ParamKind {
    /// A number in `[min, max]`; `integer` ones must be whole.
    Number { default: f64, min: f64, max: f64, step: f64, integer: bool },
    /// One of a fixed set of names.
    Choice { default: &'static str, choices: Vec<&'static str> },
}

/// One declared parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct ParamSpec {
    pub name: &'static str,
    #[serde(flatten)]
    pub kind: ParamKind,
    pub description: &'static str,
}

/// A resolved parameter value.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
#[serde(untagged)]
pub enum ParamValue {
    Number(f64),
    Choice(String),
}

/// A complete, validated parameter set (every declared parameter has a value).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct Params(BTreeMap<String, ParamValue>);

impl Params {
    /// Validates `given` (name → textual value) against `specs` and fills in defaults.
    pub fn resolve(specs: &[ParamSpec], given: &[(String, String)]) -> Result<Params> {
        let mut values = BTreeMap::new();
        for spec in specs {
            let value = match &spec.kind {
                ParamKind::Number { default, .. } => ParamValue::Number(*default),
                ParamKind::Choice { default, .. } => ParamValue::Choice(default.to_string()),
            };
            values.insert(spec.name.to_string(), value);
        }
        for (name, text) in given {
            let spec = specs.iter().find(|s| s.name == name).ok_or_else(|| {
                let known: Vec<&str> = specs.iter().map(|s| s.name).collect();
                Error::parameter(
                    name,
                    format!("unknown parameter; this codec takes: {}", known.join(", ")),
                )
            })?;
            values.insert(name.clone(), parse_value(spec, text.trim())?);
        }
        Ok(Params(values))
    }

    /// Parses a JSON object such as `{"alpha": 0.1, "weights": "uniform"}` and resolves it.
    pub fn resolve_json(specs: &[ParamSpec], json: &str) -> Result<Params> {
        let json = if json.trim().is_empty() { "{}" } else { json };
        let object: serde_json::Map<String, serde_json::Value> = serde_json::from_str(json)
            .map_err(|e| Error::parameter("params", format!("not a JSON object: {e}")))?;
        let given: Vec<(String, String)> = object
            .into_iter()
            .map(|(k, v)| {
                let text = match v {
                    serde_json::Value::String(s) => s,
                    other => other.to_string(),
                };
                (k, text)
            })
            .collect();
        Params::resolve(specs, &given)
    }

    /// A numeric parameter (declared by the codec, so present after `resolve`).
    pub fn number(&self, name: &str) -> Result<f64> {
        match self.0.get(name) {
            Some(ParamValue::Number(v)) => Ok(*v),
            _ => Err(Error::parameter(name, "missing numeric parameter")),
        }
    }

    /// A choice parameter.
    pub fn choice(&self, name: &str) -> Result<&str> {
        match self.0.get(name) {
            Some(ParamValue::Choice(v)) => Ok(v),
            _ => Err(Error::parameter(name, "missing choice parameter")),
        }
    }

    /// Name → value pairs in name order (for reports).
    pub fn iter(&self) -> impl Iterator<Item = (&String, &ParamValue)> {
        self.0.iter()
    }
}

fn parse_value(spec: &ParamSpec, text: &str) -> Result<ParamValue> {
    match &spec.kind {
        ParamKind::Number { min, max, integer, .. } => {
            let value: f64 = text
                .parse()
                .map_err(|_| Error::parameter(spec.name, format!("`{text}` is not a number")))?;
            if !value.is_finite() || value < *min || value > *max {
                return Err(Error::parameter(
                    spec.name,
                    format!("{value} is outside [{min}, {max}]"),
                ));
            }
            if *integer && value.fract() != 0.0 {
                return Err(Error::parameter(spec.name, format!("{value} must be a whole number")));
            }
            Ok(ParamValue::Number(value))
        }
        ParamKind::Choice { choices, .. } => {
            if choices.contains(&text) {
                Ok(ParamValue::Choice(text.to_string()))
            } else {
                Err(Error::parameter(
                    spec.name,
                    format!("`{text}` is not one of {}", choices.join(", ")),
                ))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn specs() -> Vec<ParamSpec> {
        vec![
            ParamSpec {
                name: "alpha",
                kind: ParamKind::Number {
                    default: 0.1,
                    min: 0.001,
                    max: 1.0,
                    step: 0.001,
                    integer: false,
                },
                description: "",
            },
            ParamSpec {
                name: "window",
                kind: ParamKind::Number {
                    default: 256.0,
                    min: 8.0,
                    max: 4096.0,
                    step: 1.0,
                    integer: true,
                },
                description: "",
            },
            ParamSpec {
                name: "weights",
                kind: ParamKind::Choice { default: "a", choices: vec!["a", "b"] },
                description: "",
            },
        ]
    }

    #[test]
    fn defaults_and_overrides() {
        let p = Params::resolve(&specs(), &[("alpha".into(), "0.25".into())]).unwrap();
        assert_eq!(p.number("alpha").unwrap(), 0.25);
        assert_eq!(p.number("window").unwrap(), 256.0);
        assert_eq!(p.choice("weights").unwrap(), "a");
    }

    #[test]
    fn rejects_unknown_out_of_range_and_fractional() {
        let s = specs();
        assert!(matches!(
            Params::resolve(&s, &[("beta".into(), "1".into())]),
            Err(Error::InvalidParameter { .. })
        ));
        assert!(Params::resolve(&s, &[("alpha".into(), "2".into())]).is_err());
        assert!(Params::resolve(&s, &[("alpha".into(), "NaN".into())]).is_err());
        assert!(Params::resolve(&s, &[("window".into(), "100.5".into())]).is_err());
        assert!(Params::resolve(&s, &[("weights".into(), "c".into())]).is_err());
    }

    #[test]
    fn json_values() {
        let p = Params::resolve_json(&specs(), r#"{"alpha": 0.5, "weights": "b"}"#).unwrap();
        assert_eq!(p.number("alpha").unwrap(), 0.5);
        assert_eq!(p.choice("weights").unwrap(), "b");
        assert!(Params::resolve_json(&specs(), "[1]").is_err());
    }
}
