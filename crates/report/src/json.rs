//! JSON documents: every document starts with its `schema` key.

use serde::Serialize;

mod at;
pub use at::document_value_at;

#[derive(Serialize)]
struct Document<'a, T: Serialize> {
    schema: &'a str,
    #[serde(flatten)]
    body: &'a T,
}

/// Pretty JSON of `body` with `"schema": schema` as its first key.
/// Non-finite numbers become `null` (serde_json's rule), so a value that is
/// "not reached" should be an `Option` in the body.
pub fn document<T: Serialize>(schema: &str, body: &T) -> String {
    let mut s = serde_json::to_string_pretty(&Document { schema, body }).unwrap_or_else(|e| {
        // Serialising plain data structs cannot fail; keep the message if it ever does.
        format!("{{\"schema\": \"{schema}\", \"error\": \"{e}\"}}")
    });
    s.push('\n');
    s
}

/// The same document as a JSON value (`schema` first; with serde_json's
/// `preserve_order`, printing it pretty gives exactly [`document`]'s text).
pub fn document_value<T: Serialize>(schema: &str, body: &T) -> serde_json::Value {
    serde_json::to_value(Document { schema, body })
        .unwrap_or_else(|e| serde_json::json!({ "schema": schema, "error": e.to_string() }))
}

#[cfg(test)]
mod tests {
    #[test]
    fn schema_comes_first() {
        #[derive(serde::Serialize)]
        struct B {
            mass_kg: f64,
        }
        let s = super::document("overturn.check.v1", &B { mass_kg: 1.0 });
        let v: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(v["schema"], "overturn.check.v1");
        assert!(s.find("schema").unwrap() < s.find("mass_kg").unwrap());
    }
}
