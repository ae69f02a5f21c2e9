//! Dotted configuration keys (`controllers.mpc.horizon`): the one walk that turns a key and a
//! value into nested TOML tables, used by [`Config::set`](super::Config::set) (a setting on
//! the command line, in Python, in `tune`'s grid) and by `tune`'s `tuned.toml`.

/// Puts `value` at the dotted `key` of `root`, creating the tables on the way (`a.b.c = v`
/// makes `[a.b]` and sets `c`). An integer given where `root` already holds a float becomes
/// that float (`10` for 10.0), so that it deserialises into a number field. Errors (the
/// message, for the caller to attach to the key) when a part of the key on the way is a value,
/// not a table.
pub fn set_dotted(root: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let (last, path) = parts.split_last().unwrap_or((&"", &[]));
    let mut table = root;
    for (i, part) in path.iter().enumerate() {
        table = table
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(Default::default()))
            .as_table_mut()
            .ok_or_else(|| format!("`{}` is not a table", parts[..=i].join(".")))?;
    }
    let value = match (table.get(*last), value) {
        (Some(toml::Value::Float(_)), toml::Value::Integer(n)) => toml::Value::Float(n as f64),
        (_, v) => v,
    };
    table.insert(last.to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn creates_tables_and_sets_the_leaf() {
        let mut t = toml::Table::new();
        set_dotted(&mut t, "controllers.mpc.horizon", 12.into()).unwrap();
        set_dotted(&mut t, "controllers.mpc.weight", 0.5.into()).unwrap();
        set_dotted(&mut t, "seed", 3.into()).unwrap();
        let text = toml::to_string(&t).unwrap();
        assert_eq!(
            text,
            "seed = 3\n\n[controllers.mpc]\nhorizon = 12\nweight = 0.5\n"
        );
    }

    #[test]
    fn an_integer_over_a_float_becomes_a_float_and_nothing_else_changes_type() {
        let mut t: toml::Table = toml::from_str("[record]\nscale = 1.0\nname = \"x\"\n").unwrap();
        set_dotted(&mut t, "record.scale", 2.into()).unwrap();
        assert_eq!(t["record"]["scale"], toml::Value::Float(2.0));
        set_dotted(&mut t, "record.name", 2.into()).unwrap();
        assert_eq!(t["record"]["name"], toml::Value::Integer(2));
        set_dotted(&mut t, "record.new", 2.into()).unwrap();
        assert_eq!(t["record"]["new"], toml::Value::Integer(2));
    }

    #[test]
    fn a_value_on_the_way_is_refused_naming_it() {
        let mut t: toml::Table = toml::from_str("[record]\nscale = 1.0\n").unwrap();
        let e = set_dotted(&mut t, "record.scale.x.y", 2.into()).unwrap_err();
        assert_eq!(e, "`record.scale` is not a table");
        // Nothing was set.
        assert_eq!(t["record"]["scale"], toml::Value::Float(1.0));
    }
}
