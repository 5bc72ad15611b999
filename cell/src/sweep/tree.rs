//! Scenario keys by dotted path (`parts.peg_diameter_m`) in the scenario's TOML tree, so a
//! spec can set any key without code per key; the scenario's own parsing and validation then
//! judge the result.

use toml::{Table, Value};

/// The value at `path`, if there is one.
pub fn get<'t>(tree: &'t Table, path: &str) -> Option<&'t Value> {
    let mut parts = path.split('.');
    let mut v = tree.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// The number at `path` (a float or an integer).
pub fn number(tree: &Table, path: &str) -> Option<f64> {
    match get(tree, path)? {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Sets `path` to `value`, creating missing tables on the way (an optional section such as
/// `control.gains`; a misspelt one is the scenario parser's error). A number replacing an
/// integer key is rounded to the nearest integer, an integer replacing a float key becomes a
/// float, so the scenario reads the type it expects. Errors: a path through a value that is
/// not a table.
pub fn set(tree: &mut Table, path: &str, value: Value) -> Result<(), String> {
    let parts: Vec<&str> = path.split('.').collect();
    let Some((leaf, parents)) = parts.split_last() else {
        return Err("empty key".to_owned());
    };
    let mut t = tree;
    for (i, p) in parents.iter().enumerate() {
        let next = t
            .entry(p.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        t = next
            .as_table_mut()
            .ok_or_else(|| format!("{} is a value, not a section", parts[..=i].join(".")))?;
    }
    let value = match (t.get(*leaf), value) {
        (Some(Value::Integer(_)), Value::Float(f)) => Value::Integer(f.round() as i64),
        (Some(Value::Float(_)), Value::Integer(i)) => Value::Float(i as f64),
        (_, v) => v,
    };
    t.insert(leaf.to_string(), value);
    Ok(())
}

/// Every leaf under `t` (a value that is not a table, or a table `stop` accepts) with its
/// dotted path below `prefix`, in key order: `[vary] placement.rcc_base_offset_m = {…}` is
/// the table `placement` holding `rcc_base_offset_m`, flattened back to its path.
pub fn leaves<'t>(
    t: &'t Table,
    prefix: &str,
    stop: &dyn Fn(&Table) -> bool,
) -> Vec<(String, &'t Value)> {
    let mut out = Vec::new();
    for (k, v) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v.as_table() {
            Some(sub) if !stop(sub) => out.extend(leaves(sub, &path, stop)),
            _ => out.push((path, v)),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree() -> Table {
        toml::from_str("[run]\nmax_ticks = 10\n[parts]\nd = 0.02\nc = { kind = \"none\" }\n")
            .unwrap()
    }

    #[test]
    fn set_keeps_the_key_type_and_creates_optional_sections() {
        let mut t = tree();
        set(&mut t, "run.max_ticks", Value::Float(2500.6)).unwrap();
        assert_eq!(get(&t, "run.max_ticks"), Some(&Value::Integer(2501)));
        set(&mut t, "parts.d", Value::Integer(1)).unwrap();
        assert_eq!(get(&t, "parts.d"), Some(&Value::Float(1.0)));
        set(&mut t, "control.gains.k", Value::Float(3.0)).unwrap();
        assert_eq!(number(&t, "control.gains.k"), Some(3.0));
        let err = set(&mut t, "parts.d.x", Value::Float(1.0)).unwrap_err();
        assert_eq!(err, "parts.d is a value, not a section");
    }

    #[test]
    fn leaves_flatten_tables_down_to_what_stop_accepts() {
        let t = tree();
        let paths: Vec<String> = leaves(&t, "", &|_| false)
            .into_iter()
            .map(|l| l.0)
            .collect();
        assert_eq!(paths, ["parts.c.kind", "parts.d", "run.max_ticks"]);
        let paths: Vec<String> = leaves(&t, "set", &|s| s.contains_key("kind"))
            .into_iter()
            .map(|l| l.0)
            .collect();
        assert_eq!(paths, ["set.parts.c", "set.parts.d", "set.run.max_ticks"]);
    }
}
