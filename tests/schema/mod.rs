//! A checker for the subset of JSON Schema (2020-12, as OpenAPI 3.1 uses it) that openapi.yaml uses:
//! `$ref` (local), `type` (one or a list), `properties`, `required`, `additionalProperties` (bool),
//! `items`, `minItems`, `maxItems`, `enum`, `minimum`, `maximum`, `exclusiveMinimum`. Any other keyword is refused, so the
//! spec cannot silently use something this checker ignores.

use serde_json::Value;

const KNOWN: [&str; 14] = [
    "$ref",
    "type",
    "properties",
    "required",
    "additionalProperties",
    "items",
    "minItems",
    "maxItems",
    "enum",
    "minimum",
    "maximum",
    "exclusiveMinimum",
    "description",
    "default",
];

/// Check `value` against `schema`, resolving `$ref`s in `root`; errors name the JSON path.
pub fn check(root: &Value, schema: &Value, value: &Value, path: &str) -> Result<(), String> {
    let obj = schema
        .as_object()
        .ok_or_else(|| format!("{path}: schema is not an object"))?;
    if let Some(k) = obj.keys().find(|k| !KNOWN.contains(&k.as_str())) {
        return Err(format!(
            "{path}: schema keyword {k:?} is not supported by the checker"
        ));
    }
    if let Some(r) = obj.get("$ref") {
        check(root, resolve(root, r)?, value, path)?;
    }
    if let Some(t) = obj.get("type") {
        check_type(t, value, path)?;
    }
    if let Some(options) = obj.get("enum").and_then(Value::as_array) {
        if !options.contains(value) {
            return Err(format!("{path}: {value} is not one of {options:?}"));
        }
    }
    check_number(obj, value, path)?;
    check_array(root, obj, value, path)?;
    check_object(root, obj, value, path)
}

fn resolve<'a>(root: &'a Value, reference: &Value) -> Result<&'a Value, String> {
    let r = reference.as_str().ok_or("$ref is not a string")?;
    let pointer = r
        .strip_prefix('#')
        .ok_or_else(|| format!("only local refs are supported: {r}"))?;
    root.pointer(pointer)
        .ok_or_else(|| format!("dangling $ref {r}"))
}

fn check_type(t: &Value, value: &Value, path: &str) -> Result<(), String> {
    let types: Vec<&str> = match t {
        Value::String(s) => vec![s.as_str()],
        Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
        _ => return Err(format!("{path}: bad type keyword {t}")),
    };
    let ok = types.iter().any(|t| match *t {
        "object" => value.is_object(),
        "array" => value.is_array(),
        "string" => value.is_string(),
        "boolean" => value.is_boolean(),
        "null" => value.is_null(),
        "number" => value.is_number(),
        "integer" => value.is_i64() || value.is_u64(),
        _ => false,
    });
    if ok {
        Ok(())
    } else {
        Err(format!("{path}: expected {types:?}, got {value}"))
    }
}

fn check_number(
    obj: &serde_json::Map<String, Value>,
    value: &Value,
    path: &str,
) -> Result<(), String> {
    let Some(x) = value.as_f64() else {
        return Ok(());
    };
    if obj
        .get("minimum")
        .and_then(Value::as_f64)
        .is_some_and(|m| x < m)
    {
        return Err(format!("{path}: {x} is below the minimum"));
    }
    if obj
        .get("exclusiveMinimum")
        .and_then(Value::as_f64)
        .is_some_and(|m| x <= m)
    {
        return Err(format!("{path}: {x} is not above the exclusive minimum"));
    }
    if obj
        .get("maximum")
        .and_then(Value::as_f64)
        .is_some_and(|m| x > m)
    {
        return Err(format!("{path}: {x} is above the maximum"));
    }
    Ok(())
}

fn check_array(
    root: &Value,
    obj: &serde_json::Map<String, Value>,
    value: &Value,
    path: &str,
) -> Result<(), String> {
    let Some(items) = value.as_array() else {
        return Ok(());
    };
    let n = items.len() as u64;
    if obj
        .get("minItems")
        .and_then(Value::as_u64)
        .is_some_and(|m| n < m)
    {
        return Err(format!("{path}: {n} items, fewer than minItems"));
    }
    if obj
        .get("maxItems")
        .and_then(Value::as_u64)
        .is_some_and(|m| n > m)
    {
        return Err(format!("{path}: {n} items, more than maxItems"));
    }
    if let Some(schema) = obj.get("items") {
        for (i, item) in items.iter().enumerate() {
            check(root, schema, item, &format!("{path}[{i}]"))?;
        }
    }
    Ok(())
}

fn check_object(
    root: &Value,
    obj: &serde_json::Map<String, Value>,
    value: &Value,
    path: &str,
) -> Result<(), String> {
    let Some(fields) = value.as_object() else {
        return Ok(());
    };
    for name in obj
        .get("required")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .filter_map(Value::as_str)
    {
        if !fields.contains_key(name) {
            return Err(format!("{path}: missing required {name:?}"));
        }
    }
    let properties = obj.get("properties").and_then(Value::as_object);
    for (name, field) in fields {
        match properties.and_then(|p| p.get(name)) {
            Some(schema) => check(root, schema, field, &format!("{path}.{name}"))?,
            None if obj.get("additionalProperties") == Some(&Value::Bool(false)) => {
                return Err(format!("{path}: unexpected property {name:?}"));
            }
            None => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::check;
    use serde_json::json;

    #[test]
    fn the_checker_rejects_what_it_should() {
        let root = json!({"defs": {"P": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}}});
        let schema = json!({"type": "object", "additionalProperties": false, "required": ["p"],
            "properties": {"p": {"$ref": "#/defs/P"}, "n": {"type": "integer", "minimum": 1, "enum": [1, 2]},
                           "t": {"type": "number", "exclusiveMinimum": 0}}});
        assert!(check(&root, &schema, &json!({"p": [1.5, 2], "n": 2}), "$").is_ok());
        for bad in [
            json!({"n": 1}),
            json!({"p": [1]}),
            json!({"p": [1, "x"]}),
            json!({"p": [1, 2], "q": 0}),
            json!({"p": [1, 2], "n": 0}),
            json!({"p": [1, 2], "t": 0}),
            json!({"p": [1, 2], "n": 1.5}),
            json!({"p": [1, 2], "n": 3}),
            json!([]),
        ] {
            assert!(check(&root, &schema, &bad, "$").is_err(), "{bad}");
        }
        assert!(check(&root, &json!({"oneOf": []}), &json!(1), "$").is_err());
    }
}
