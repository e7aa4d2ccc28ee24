//! `--set key.path=value` and `--unset key.path`: command-line changes to a scene, merged into
//! its TOML tree before it is deserialised, so that an unknown key set this way is refused by
//! name like one in the file.
//!
//! Both travel as one ordered list of arguments: `key.path=value` sets a key, `-key.path`
//! removes one (key paths never start with `-`). Removing is what lets a study run an adaptive
//! method (`rtol`) from a base scene written for a fixed-step one (`cfl`).

use super::errors::SceneError;
use toml::Value;

/// Parses the right-hand side of `--set` as a TOML value (`800`, `"bdf"`, `[0.0, 1.0]`,
/// `{ nu = 0.1 }`); text that is not TOML is taken as a bare string, so `method=bdf` works.
pub fn parse_value(text: &str) -> Value {
    let document = format!("value = {text}");
    match document.parse::<toml::Table>() {
        Ok(mut table) => table
            .remove("value")
            .unwrap_or_else(|| Value::String(text.to_string())),
        Err(_) => Value::String(text.to_string()),
    }
}

/// The argument that removes `path` (what `--unset path` stands for in the list).
pub fn unset_argument(path: &str) -> String {
    format!("-{path}")
}

/// Applies one `key.path=value` to `root`, creating missing intermediate tables, or removes
/// the key of a `-key.path`.
///
/// Errors: no `=`, an empty key segment, a path through a value that is not a table, or a key
/// to remove that the scene does not have (a misspelt `--unset` would otherwise do nothing).
pub fn apply(root: &mut Value, argument: &str) -> Result<(), SceneError> {
    let fail = |message: String| SceneError::Override {
        argument: argument.to_string(),
        message,
    };
    if let Some(path) = argument.strip_prefix('-') {
        return remove(root, path.trim()).map_err(fail);
    }
    let (path, text) = argument
        .split_once('=')
        .ok_or_else(|| fail("expected key.path=value".to_string()))?;
    let keys: Vec<&str> = path.trim().split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(fail(format!("'{path}' has an empty key")));
    }
    let (last, parents) = keys.split_last().expect("split always yields one segment");
    let mut node = root;
    for (depth, key) in parents.iter().enumerate() {
        let Value::Table(table) = node else {
            return Err(fail(format!(
                "'{}' is not a table",
                keys[..depth].join(".")
            )));
        };
        node = table
            .entry(key.to_string())
            .or_insert_with(|| Value::Table(toml::Table::new()));
    }
    let Value::Table(table) = node else {
        return Err(fail(format!("'{}' is not a table", parents.join("."))));
    };
    table.insert(last.to_string(), parse_value(text.trim()));
    Ok(())
}

/// Removes the key at `path`; the error names the first segment that is missing.
fn remove(root: &mut Value, path: &str) -> Result<(), String> {
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(format!("'{path}' has an empty key"));
    }
    let (last, parents) = keys.split_last().expect("split always yields one segment");
    let mut node = root;
    for (depth, key) in parents.iter().enumerate() {
        node = match node {
            Value::Table(table) => table.get_mut(*key),
            _ => None,
        }
        .ok_or_else(|| {
            format!(
                "there is no '{}' to unset in the scene",
                keys[..=depth].join(".")
            )
        })?;
    }
    let removed = match node {
        Value::Table(table) => table.remove(*last),
        _ => None,
    };
    removed
        .map(|_| ())
        .ok_or_else(|| format!("there is no '{path}' to unset in the scene"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree(text: &str) -> Value {
        Value::Table(text.parse::<toml::Table>().unwrap())
    }

    #[test]
    fn toml_values_keep_their_type_and_bare_words_become_strings() {
        assert_eq!(parse_value("800"), Value::Integer(800));
        assert_eq!(parse_value("0.25"), Value::Float(0.25));
        assert_eq!(parse_value("\"bdf\""), Value::String("bdf".into()));
        assert_eq!(parse_value("bdf"), Value::String("bdf".into()));
        assert_eq!(
            parse_value("[1.0, 2.0]"),
            Value::Array(vec![Value::Float(1.0), Value::Float(2.0)])
        );
    }

    #[test]
    fn nested_keys_are_replaced_or_created() {
        let mut root = tree("[scheme]\nresolution = 400\n");
        apply(&mut root, "scheme.resolution=800").unwrap();
        apply(&mut root, "physics.viscosity.nu=0.1").unwrap();
        assert_eq!(root["scheme"]["resolution"], Value::Integer(800));
        assert_eq!(root["physics"]["viscosity"]["nu"], Value::Float(0.1));
    }

    #[test]
    fn unset_removes_a_key_and_refuses_one_that_is_absent() {
        let mut root = tree("[integrator]\nmethod = \"rk4\"\ncfl = 0.5\n");
        apply(&mut root, &unset_argument("integrator.cfl")).unwrap();
        apply(&mut root, "integrator.rtol=1e-6").unwrap();
        assert!(root["integrator"].get("cfl").is_none());
        assert_eq!(root["integrator"]["rtol"], Value::Float(1e-6));
        for absent in ["integrator.cfl", "integrator.dt", "physics.gravity"] {
            let error = apply(&mut root, &unset_argument(absent)).unwrap_err();
            assert!(error.to_string().contains("to unset"), "{error}");
        }
    }

    #[test]
    fn malformed_arguments_are_refused() {
        let mut root = tree("name = \"a\"\n");
        for bad in ["noequals", "a..b=1", "name.x=1"] {
            let error = apply(&mut root, bad).unwrap_err();
            assert!(
                error.to_string().starts_with(&format!("--set {bad}")),
                "{error}"
            );
        }
    }
}
