//! todo
pub struct Bench;
impl Bench {
    pub fn text(&self) -> String {
        String::new()
    }
    pub fn json(&self) -> serde_json::Value {
        serde_json::Value::Null
    }
}
pub fn run(_quick: bool) -> Bench {
    Bench
}
