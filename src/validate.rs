//! todo
pub struct Report;
impl Report {
    pub fn table(&self) -> String {
        String::new()
    }
    pub fn json(&self) -> serde_json::Value {
        serde_json::Value::Null
    }
    pub fn all_pass(&self) -> bool {
        false
    }
}
pub fn run_all(_quick: bool) -> Report {
    Report
}
