//! todo
pub fn run(_quick: bool) -> anyhow::Result<serde_json::Value> {
    Ok(serde_json::Value::Null)
}
