//! Controller parameters as typed configs: one serde struct per controller, declared
//! with `param_set!`, whose fields are the `--param` names, each with its doc, unit
//! and valid range written once. `--param`, a TOML run file's `[params]`, a recording's
//! `controller.*` header keys and `reachlab list` all go through it: values arrive as
//! JSON text by name ([`Controller::set_params`], laid
//! over the struct by `fields::with_fields`) and leave as
//! [`Param`]s.

use super::Controller;
use crate::error::{Error, Result, join_names};
use std::collections::BTreeMap;
use std::fmt;

/// A parameter's value: a number (in its unit) or a switch.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// A number, in the parameter's unit.
    Number(f64),
    /// A switch.
    Switch(bool),
}

impl ParamValue {
    /// The number, or `None` for a switch.
    pub fn as_f64(self) -> Option<f64> {
        match self {
            ParamValue::Number(x) => Some(x),
            ParamValue::Switch(_) => None,
        }
    }
}

/// Numbers as Rust prints them (shortest text that reads back to the same f64: `5`,
/// `0.05`), switches as `true` / `false`: the text a recording's header keeps.
impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Number(x) => write!(f, "{x}"),
            ParamValue::Switch(b) => write!(f, "{b}"),
        }
    }
}

/// One tunable controller parameter, listed by `reachlab list` and recorded in metadata.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Param {
    /// Name as used in `--param name=value`.
    pub name: &'static str,
    /// Current value.
    pub value: ParamValue,
    /// Units (`1` for a dimensionless number, `switch` for true / false).
    pub unit: &'static str,
    /// What it does.
    pub doc: &'static str,
}

/// A controller's parameter struct (declared with `param_set!`).
pub trait ParamSet: serde::Serialize + serde::de::DeserializeOwned + Clone {
    /// Every parameter with its current value, unit and doc, in declaration order
    /// (a field that is `None` is not a parameter of this controller and is left out).
    fn list(&self) -> Vec<Param>;
    /// Checks every value against its range; the error names the parameter.
    fn check(&self) -> Result<()>;
}

/// `params` of `controller` with the named fields replaced (each value JSON text:
/// `5`, `0.05`, `true`) and checked: an unknown name, a value of the wrong type or out
/// of range is an error that names it and lists the valid names.
pub fn with<P: ParamSet>(controller: &str, params: &P, fields: &BTreeMap<String, String>) -> Result<P> {
    let changed = crate::fields::with_fields(&format!("controller {controller}"), "parameter", params, fields)?;
    changed.check()?;
    Ok(changed)
}

/// Sets a wrapper's (minjerk's, detour's) parameters: those named in `own`'s list on
/// `own`, every other on the controller it wraps. A name neither knows is an error
/// listing both; nothing changes unless every value is valid.
pub(crate) fn set_wrapped<P: ParamSet>(
    wrapper: &str,
    own: &mut P,
    inner: &mut dyn Controller,
    fields: &BTreeMap<String, String>,
) -> Result<()> {
    let mine: Vec<&str> = own.list().iter().map(|p| p.name).collect();
    let (for_me, for_inner): (BTreeMap<_, _>, BTreeMap<_, _>) =
        fields.iter().map(|(k, v)| (k.clone(), v.clone())).partition(|(k, _)| mine.contains(&k.as_str()));
    let theirs: Vec<&str> = inner.params().iter().map(|p| p.name).collect();
    if let Some(unknown) = for_inner.keys().find(|k| !theirs.contains(&k.as_str())) {
        return Err(Error::UnknownName {
            kind: "parameter",
            name: unknown.clone(),
            valid: join_names(mine.iter().chain(&theirs).copied()),
        });
    }
    let changed = with(wrapper, own, &for_me)?;
    inner.set_params(&for_inner)?;
    *own = changed;
    Ok(())
}

/// The range a numeric parameter must lie in.
#[derive(Debug, Clone, Copy)]
pub enum Range {
    /// Finite and > 0.
    Positive,
    /// Finite and ≥ 0 (0 usually switches something off).
    NonNegative,
    /// Any value of the type (switches).
    Any,
}

/// A parameter field's type: how it is listed and checked.
pub trait ParamField: Copy {
    /// Its value, or `None` when the field is absent (an `Option` that is `None`).
    fn value(self) -> Option<ParamValue>;
    /// Checks it against `range`; the error names `name`.
    fn check(self, name: &str, range: Range) -> Result<()>;
}

impl ParamField for f64 {
    fn value(self) -> Option<ParamValue> {
        Some(ParamValue::Number(self))
    }
    fn check(self, name: &str, range: Range) -> Result<()> {
        let (ok, valid) = match range {
            Range::Positive => (self > 0.0, "> 0"),
            Range::NonNegative => (self >= 0.0, "≥ 0"),
            Range::Any => (true, "finite"),
        };
        if ok && self.is_finite() {
            Ok(())
        } else {
            Err(Error::InvalidValue { what: format!("parameter {name}"), why: format!("{self} is not {valid}") })
        }
    }
}

impl ParamField for Option<f64> {
    fn value(self) -> Option<ParamValue> {
        self.map(ParamValue::Number)
    }
    fn check(self, name: &str, range: Range) -> Result<()> {
        self.map_or(Ok(()), |x| x.check(name, range))
    }
}

impl ParamField for bool {
    fn value(self) -> Option<ParamValue> {
        Some(ParamValue::Switch(self))
    }
    fn check(self, _: &str, _: Range) -> Result<()> {
        Ok(())
    }
}

/// Reads a switch from `true` / `false`, or from `1` / `0` as recordings made before
/// switches were typed wrote them.
pub(crate) fn switch<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<bool, D::Error> {
    use serde::de::Error as _;
    match <serde_json::Value as serde::Deserialize>::deserialize(d)? {
        serde_json::Value::Bool(b) => Ok(b),
        serde_json::Value::Number(n) if n.as_f64() == Some(1.0) => Ok(true),
        serde_json::Value::Number(n) if n.as_f64() == Some(0.0) => Ok(false),
        other => Err(D::Error::custom(format!("{other} is neither true (or 1) nor false (or 0)"))),
    }
}

/// Declares a controller's parameter struct: each field `pub NAME: TYPE, "UNIT", RANGE;`
/// with its doc comment (the text `reachlab list` prints) and, optionally, serde
/// attributes after it. TYPE is `f64`, `Option<f64>` (a parameter only some
/// configurations have, left out when `None`) or `bool`; RANGE a [`Range`] variant.
macro_rules! param_set {
    (
        $(#[doc = $struct_doc:literal])*
        pub struct $name:ident {
            $(
                $(#[doc = $doc:literal])*
                $(#[serde($($serde:tt)*)])*
                pub $field:ident: $ty:ty, $unit:literal, $range:ident;
            )*
        }
    ) => {
        $(#[doc = $struct_doc])*
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
        pub struct $name {
            $(
                $(#[doc = $doc])*
                #[doc = concat!("\n\nUnit: ", $unit, ".")]
                $(#[serde($($serde)*)])*
                pub $field: $ty,
            )*
        }

        impl $crate::controllers::params::ParamSet for $name {
            fn list(&self) -> Vec<$crate::controllers::Param> {
                use $crate::controllers::params::ParamField;
                let mut out = Vec::new();
                $(
                    if let Some(value) = self.$field.value() {
                        out.push($crate::controllers::Param {
                            name: stringify!($field),
                            value,
                            unit: $unit,
                            doc: concat!($($doc),*).trim_ascii(),
                        });
                    }
                )*
                out
            }

            fn check(&self) -> $crate::Result<()> {
                use $crate::controllers::params::{ParamField, Range};
                $( self.$field.check(stringify!($field), Range::$range)?; )*
                Ok(())
            }
        }
    };
}
pub(crate) use param_set;

/// The [`Controller`] methods `params` and `set_params` of a controller whose parameters
/// are its `params` field (a [`ParamSet`]), for use inside its `impl Controller`.
macro_rules! param_methods {
    () => {
        fn params(&self) -> Vec<$crate::controllers::Param> {
            $crate::controllers::ParamSet::list(&self.params)
        }

        fn set_params(&mut self, fields: &std::collections::BTreeMap<String, String>) -> $crate::Result<()> {
            self.params = $crate::controllers::params::with(self.name(), &self.params, fields)?;
            Ok(())
        }
    };
}
pub(crate) use param_methods;
